# Warnings are errors in our own code only; third-party headers come in as SYSTEM includes.
add_library(svx_warnings INTERFACE)
target_compile_options(svx_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)
