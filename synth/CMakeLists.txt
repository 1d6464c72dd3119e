# Analytic scenes with exact ground truth, and the bounded-memory generator of their volumes.
add_library(svx_synth STATIC
  presets.cpp scene.cpp scene_file.cpp scene_volume_reader.cpp shape.cpp volume_generator.cpp)
target_link_libraries(svx_synth
  PUBLIC svx_core TBB::tbb fmt::fmt
  PRIVATE svx_toml svx_warnings)
