#pragma once
// Readers whose library is known to abort or overrun on damaged input run in a child process.
//
// GDCM 3.0 (Debian 12's, built with assertions) aborts the process on some damaged DICOM data
// sets, and libhdf5 1.10.8 reads past a heap buffer inside H5Dread on some damaged HDF5 files
// (docs/RELIABILITY.md). A damaged file must be an error naming it, not the end of svx-build,
// the viewer or a Python session. So open_volume() opens DICOM series and HDF5 datasets in
// `svx-read-worker`, a process of its own, and every box is read there:
//
//   parent                                   svx-read-worker SPEC OPTIONS_JSON
//   posix_spawn; socket pair at fd 3, memfd  opens SPEC with the in-process reader
//   at fd 4                    <- one line   {"ok": true, "info": {...}} or {"ok": false, ...}
//   grow the memfd, then
//   {"op": "read", "lo", "hi", "bytes"} ->   reads the box into the memfd (mapped by both)
//                              <- one line   {"ok": true} or {"ok": false, "kind", "message"}
//   memcpy from the memfd into dst
//   {"op": "io"}                         ->  its /proc/self/io (VolumeReader::worker_io)
//                              <- one line   {"ok": true, "rchar", "read_bytes"}
//   close the socket             ->          exits 0
//
// Errors the worker's reader throws come back as the same exception type and message. A worker
// that dies (a signal, or an exit without a reply) makes the read an InputError naming the file,
// the library and the signal; the reader is then unusable and says so on every later call.
// Reads are serialised per reader (one worker each); the box bytes are copied once more than in
// process, out of the shared memory.
//
// The worker binary is $SVX_READ_WORKER, else svx-read-worker beside the running executable,
// else the one this build made; SVX_READ_WORKER=none, or no worker found, reads in this process
// and the volume's warnings say so.

#include <memory>
#include <string>

#include "io/volume_reader.h"

namespace svx {

// `library` names what the worker protects against, for messages ("GDCM", "libhdf5").
std::unique_ptr<VolumeReader> open_isolated_volume(const std::string& spec,
                                                   const VolumeOpenOptions& options,
                                                   const std::string& library);

// svx-read-worker's main (app/read_worker_main.cpp): argv = SPEC OPTIONS_JSON.
int run_read_worker(int argc, char** argv);

}  // namespace svx
