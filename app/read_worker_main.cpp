// svx-read-worker: reads one DICOM series or HDF5 dataset for the svx process that started it
// (io/isolated_reader.h).
#include "io/isolated_reader.h"

int main(int argc, char** argv) {
  return svx::run_read_worker(argc, argv);
}
