# Analytic scenes with exact ground truth, and the bounded-memory generator of their volumes.
file(GLOB SVX_SYNTH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(svx_synth STATIC ${SVX_SYNTH_SOURCES})
target_link_libraries(svx_synth
  PUBLIC svx_core TBB::tbb fmt::fmt
  PRIVATE tomlplusplus::tomlplusplus svx_warnings)
