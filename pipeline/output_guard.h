#pragma once
// Checks of a build's output path made before any work: it must not be a directory, and neither
// it nor anything the build writes beside it (the "<output>.work" checkpoints, the lock file, the
// partial database) may be, alias or contain one of the input files, so that no build can ever
// overwrite or delete its own input (svx-build x.nii -o x.nii --overwrite).

#include <filesystem>
#include <string>
#include <vector>

namespace svx {

// The paths a build of `output` writes: the output, "<output>.partial", "<output>.lock" and the
// work directory "<output>.work".
std::vector<std::filesystem::path> build_output_paths(const std::filesystem::path& output);

// Throws InputError naming the output and the input when an output path is an input file or the
// same file under another name (std::filesystem::equivalent: hard links, symbolic links, "./x"),
// or when an input lies inside the work directory; and when the output is a directory.
void check_output_path(const std::filesystem::path& output,
                       const std::vector<std::string>& input_files);

}  // namespace svx
