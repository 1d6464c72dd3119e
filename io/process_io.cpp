#include "io/process_io.h"

#include <fstream>
#include <string>

namespace svx {

ProcessIo self_process_io() {
  std::ifstream in("/proc/self/io");
  std::string key;
  uint64_t value = 0;
  ProcessIo io;
  while (in >> key >> value) {
    if (key == "rchar:") io.rchar = value;
    if (key == "read_bytes:") io.read_bytes = value;
  }
  return io;
}

}  // namespace svx
