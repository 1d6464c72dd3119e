# The accuracy study (docs/ACCURACY.md): image, silhouette, bleeding and split-plane metrics
# against analytic ground truth (svx_accuracy), and the measuring tool svx-accuracy that
# bench/accuracy_sweep.sh drives. Needs the renderer (CPU backend) and the single-process build.
add_library(svx_accuracy STATIC analytic_render.cpp image_metrics.cpp plane_metrics.cpp accuracy_scenes.cpp)
target_link_libraries(svx_accuracy PUBLIC svx_render svx_merge svx_synth svx_io svx_db svx_core PRIVATE svx_warnings)

add_executable(svx-accuracy accuracy_main.cpp)
target_link_libraries(svx-accuracy PRIVATE svx_accuracy svx_render svx_merge svx_pipeline svx_synth
  CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json svx_warnings)
