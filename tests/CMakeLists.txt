# One GoogleTest binary per stage folder; test files mirror the source tree
# (tests/core/plane_codec_test.cpp tests core/plane_codec.*).
include(GoogleTest)

# Real volumes shipped in data/ (see data/README.md for provenance).
set(SVX_TEST_DATA_DIR ${PROJECT_SOURCE_DIR}/data)

# svx_add_test_suite(<target> <folder> SOURCES <files of tests/<folder>> LIBS <libraries>):
# the sources are listed, as every folder's CMakeLists.txt lists its own (no globs; CTest
# style.source_lists checks that no source file is left out).
function(svx_add_test_suite name folder)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "SOURCES;LIBS")
  list(TRANSFORM arg_SOURCES PREPEND ${folder}/)
  add_executable(${name} ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE ${arg_LIBS} GTest::gtest_main svx_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    SVX_TEST_DATA_DIR="${SVX_TEST_DATA_DIR}"
    SVX_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${folder})
  # DICOM and HDF5 inputs are read by svx-read-worker (io/isolated_reader.h).
  if(TARGET svx-read-worker)
    add_dependencies(${name} svx-read-worker)
  endif()
endfunction()

svx_add_test_suite(svx_core_tests core
  SOURCES cube_partitions_test.cpp enum_names_test.cpp plane_codec_test.cpp split_construction_test.cpp toml_fields_test.cpp two_means_test.cpp
  LIBS svx_core svx_toml)
svx_add_test_suite(svx_db_tests db
  SOURCES database_atomicity_test.cpp database_concurrency_test.cpp database_corruption_test.cpp
          database_format_test.cpp database_roundtrip_test.cpp
  LIBS svx_db)
svx_add_test_suite(svx_io_tests io
  SOURCES bad_input_test.cpp byte_order_test.cpp chunk_runs_test.cpp dicom_reader_test.cpp hdf5_reader_test.cpp
          inflate_index_test.cpp isolated_reader_test.cpp metaimage_reader_test.cpp nifti_reader_test.cpp
          nrrd_reader_test.cpp raw_reader_test.cpp real_volumes_test.cpp tiff_reader_test.cpp
          value_mapping_test.cpp volume_reader_test.cpp zarr_reader_test.cpp
  LIBS svx_io svx_hdf5 ZLIB::ZLIB TIFF::TIFF PkgConfig::BLOSC svx_gdcm)
svx_add_test_suite(svx_partition_tests partition
  SOURCES build_plan_test.cpp octree_layout_test.cpp
  LIBS svx_partition)
svx_add_test_suite(svx_pipeline_tests pipeline
  SOURCES baseline_pyramid_test.cpp build_fingerprint_test.cpp build_guard_test.cpp
          build_input_test.cpp build_job_test.cpp cpu_set_test.cpp input_read_ratio_test.cpp
          level_builds_test.cpp
          unit_file_test.cpp work_segments_test.cpp
  LIBS svx_merge svx_pipeline svx_io svx_db svx_hdf5)
svx_add_test_suite(svx_merge_tests merge
  SOURCES octree_builder_test.cpp
  LIBS svx_merge svx_io svx_db)
svx_add_test_suite(svx_synth_tests synth
  SOURCES scene_file_test.cpp scene_test.cpp scene_volume_reader_test.cpp shape_test.cpp
          volume_generator_test.cpp
  LIBS svx_synth)
if(TARGET svx_render)
  svx_add_test_suite(svx_render_tests render
    SOURCES brick_cache_test.cpp corrupt_record_test.cpp device_layout_test.cpp
            empty_space_skipping_test.cpp
            label_volume_test.cpp lod_cut_test.cpp ray_caster_test.cpp render_names_test.cpp
            render_settings_test.cpp streaming_test.cpp trilinear_gradient_test.cpp
    LIBS svx_accuracy svx_render svx_render_flags svx_merge svx_synth CLI11::CLI11)
endif()
if(TARGET svx-view)
  add_subdirectory(viewer)  # the viewer under Xvfb (tests/viewer/CMakeLists.txt)
endif()
# Hard cases across primitive, build and both render backends (ARCHITECTURE §5), label `stability`;
# the render cases' CUDA instances skip where there is no device (bench/gpu_stability.sh runs
# them on a GPU machine).
if(TARGET svx_accuracy)
  svx_add_test_suite(svx_accuracy_tests accuracy
    SOURCES image_metrics_test.cpp
    LIBS svx_accuracy)
  svx_add_test_suite(svx_stability_tests stability
    SOURCES build_stability_test.cpp primitive_stability_test.cpp render_stability_test.cpp
    LIBS svx_accuracy svx_render svx_merge svx_pipeline svx_synth svx_io svx_db)
endif()
svx_add_test_suite(svx_app_tests app
  SOURCES cli_test.cpp hardening_cli_test.cpp label_cli_test.cpp
  LIBS svx_db nlohmann_json::nlohmann_json)
# The CLI tests run the programs themselves (and write their inputs with the header-only
# tests/render/label_tiles.h).
add_dependencies(svx_app_tests svx svx-build)
if(TARGET svx-render)
  add_dependencies(svx_app_tests svx-render)
endif()
target_include_directories(svx_app_tests PRIVATE ${PROJECT_SOURCE_DIR})

# Fault injection on the writer paths (tests/fault): an LD_PRELOAD shim fails write, fsync or
# rename (ENOSPC, EIO) or shortens writes; svx-build must fail cleanly and resume to the same
# content.
add_library(svx_fault_shim SHARED fault/fault_shim.c)
target_link_libraries(svx_fault_shim PRIVATE ${CMAKE_DL_LIBS})
add_test(NAME fault.writer_paths
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fault/run_fault_cases.sh ${PROJECT_BINARY_DIR}/app
                 $<TARGET_FILE:svx_fault_shim>)
set_tests_properties(fault.writer_paths PROPERTIES LABELS fault TIMEOUT 600)
add_dependencies(svx_app_tests svx_fault_shim)

if(SVX_HAVE_CUDA)
  add_subdirectory(cuda)
endif()

# The distributed build through the real programs under mpirun (tests/mpi/run_mpi_case.sh), and
# the sbatch scripts of slurm/ on a real Slurm cluster. Two MPI jobs at once would fight
# over the cores (and 3-rank cases oversubscribe already): RESOURCE_LOCK serialises them.
find_program(SVX_MPIRUN mpirun)
if(SVX_MPIRUN)
  set(svx_mpi_env "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  foreach(case identical_label identical_intensity kill_injected kill_external changed_config
               summary_totals assembly_threads commit_notices merge_only bad_input full_disk)
    add_test(NAME mpi.${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/run_mpi_case.sh ${PROJECT_BINARY_DIR}/app ${case})
    set_tests_properties(mpi.${case} PROPERTIES LABELS mpi RESOURCE_LOCK mpi TIMEOUT 300
                         ENVIRONMENT "${svx_mpi_env}")
  endforeach()
  add_test(NAME slurm.check_scripts
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/check_scripts.sh ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR}/app)
  set_tests_properties(slurm.check_scripts PROPERTIES LABELS slurm TIMEOUT 60)
  # A one-node Slurm cluster (munged, slurmctld, slurmd) started by the test; its jobs use both
  # cores, like the mpi cases.
  add_test(NAME slurm.cluster
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/cluster_test.sh ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR}/app)
  set_tests_properties(slurm.cluster PROPERTIES LABELS slurm RESOURCE_LOCK mpi TIMEOUT 300
                       ENVIRONMENT "${svx_mpi_env}")
endif()

# The include rule of docs/ARCHITECTURE.md §6 (who may include whom), over every source file.
if(Python3_Interpreter_FOUND)
  add_test(NAME style.include_rule
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-includes.py)
  set_tests_properties(style.include_rule PROPERTIES LABELS style)
  # Every source file named in a CMakeLists.txt (no globs): a file left out is not built.
  add_test(NAME style.source_lists
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-sources.py)
  set_tests_properties(style.source_lists PROPERTIES LABELS style)
endif()
# Formatting: every tracked source file as clang-format 14 makes it (scripts/check-format.sh).
find_program(SVX_CLANG_FORMAT clang-format-14)
find_package(Git QUIET)
if(NOT SVX_CLANG_FORMAT)
  message(WARNING "clang-format-14 not found: the style.format test is left out "
                  "(scripts/install-deps.sh installs it)")
elseif(GIT_EXECUTABLE AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  add_test(NAME style.format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-format.sh)
  set_tests_properties(style.format PROPERTIES LABELS style
                       ENVIRONMENT "CLANG_FORMAT=${SVX_CLANG_FORMAT}")
endif()
