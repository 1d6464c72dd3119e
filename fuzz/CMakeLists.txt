# libFuzzer targets, one per parser of untrusted bytes (docs/RELIABILITY.md). Clang only:
# scripts/fuzz.sh configures them into build-fuzz/ with every library compiled
# -fsanitize=fuzzer-no-link,address,undefined, so the main build stays gcc.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SVX_BUILD_FUZZERS needs clang (libFuzzer): use scripts/fuzz.sh")
endif()
set(SVX_FUZZ_SECONDS 15 CACHE STRING "seconds each target runs under ctest -L fuzz")
set(SVX_FUZZ_TARGETS nrrd metaimage nifti raw hdf5 tiff zarr dicom inflate record scene_toml job_toml)
# scripts/fuzz.sh builds them all through this one target (the list above is the only one).
add_custom_target(svx_fuzzers)
add_dependencies(svx_fuzzers svx-read-worker)  # fuzz_hdf5 and fuzz_dicom read through it
foreach(name ${SVX_FUZZ_TARGETS})
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE svx_render svx_synth svx_pipeline svx_io svx_db svx_hdf5)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(svx_fuzzers fuzz_${name})
  add_test(NAME fuzz.${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:fuzz_${name}>
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${SVX_FUZZ_SECONDS})
  math(EXPR timeout "${SVX_FUZZ_SECONDS} * 4 + 60")
  # libhdf5 1.10.8 (Debian 12) overflows a heap buffer inside H5Dread on some damaged files
  # (docs/RELIABILITY.md): its target runs on demand (-L known-libhdf5), not in CI's bounded runs.
  # GDCM 3.0 (Debian 12's, built with assertions) aborts on damaged DICOM data sets
  # (FileMetaInformation::ReadCompat: "is.good()"): the same, -L known-libgdcm.
  set(label fuzz)
  if(name STREQUAL "hdf5")
    set(label known-libhdf5)
  elseif(name STREQUAL "dicom")
    set(label known-libgdcm)
  endif()
  set_tests_properties(fuzz.${name} PROPERTIES LABELS ${label} TIMEOUT ${timeout})
endforeach()
