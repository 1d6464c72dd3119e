#include "pipeline/build_input.h"

namespace svx {

std::unique_ptr<VolumeReader> open_build_input(const std::string& spec,
                                               const VolumeOpenOptions& options) {
  return open_volume(spec, options);
}

}  // namespace svx
