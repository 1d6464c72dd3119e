# svx's own code builds warning-free: every target of ours links svx_warnings, which turns the
# warning set on for C++ and for CUDA (nvcc's own diagnostics and its host compiler's), and makes
# warnings errors unless SVX_WERROR is OFF. Third-party headers come in as SYSTEM includes.
option(SVX_WERROR "Treat warnings in svx's own code as errors" ON)

set(SVX_CXX_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
# nvcc's generated host code is not -Wpedantic clean (line directives); the rest applies.
set(SVX_CUDA_HOST_WARNINGS -Wall -Wextra -Wshadow -Wconversion -Wno-sign-conversion)
if(SVX_WERROR)
  list(APPEND SVX_CXX_WARNINGS -Werror)
  list(APPEND SVX_CUDA_HOST_WARNINGS -Werror)
endif()
# One -Xcompiler=FLAG per flag: CMake de-duplicates repeated bare "-Xcompiler" tokens.
list(TRANSFORM SVX_CUDA_HOST_WARNINGS PREPEND "-Xcompiler=" OUTPUT_VARIABLE svx_cuda_host_flags)

add_library(svx_warnings INTERFACE)
target_compile_options(svx_warnings INTERFACE
  "$<$<COMPILE_LANGUAGE:CXX>:${SVX_CXX_WARNINGS}>"
  "$<$<COMPILE_LANGUAGE:CUDA>:${svx_cuda_host_flags}>"
  "$<$<AND:$<COMPILE_LANGUAGE:CUDA>,$<BOOL:${SVX_WERROR}>>:-Werror=all-warnings>")
