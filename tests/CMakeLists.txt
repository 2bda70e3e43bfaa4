include(GoogleTest)

add_library(tb_test_support STATIC support/fixture_dataset.cpp support/surfaces.cpp support/torso_cloud.cpp)
target_include_directories(tb_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tb_test_support PUBLIC torsobench::io torsobench::cloud PRIVATE torsobench::ground_truth opencv_imgproc)
torsobench_warnings(tb_test_support)

add_executable(make_noisy_copy support/make_noisy_copy.cpp)
target_link_libraries(make_noisy_copy PRIVATE torsobench::io)

# One test executable per library folder keeps link times short and failures easy to place.
function(torsobench_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE tb_test_support GTest::gtest_main)
  torsobench_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${name})
endfunction()

torsobench_test(test_io
  io/test_camera_model.cpp
  io/test_deflate.cpp
  io/test_roundtrip.cpp
  io/test_errors.cpp
  io/test_pairs_cli.cpp
  io/test_layouts.cpp)
target_link_libraries(test_io PRIVATE torsobench::reports opencv_imgcodecs opencv_imgproc PkgConfig::libdeflate)
# The CLI that test_io runs: this build's, or (the sanitizer build, scripts/sanitize.sh) a given
# one, so that instrumenting the loaders does not mean compiling all of PCL's code again.
set(TORSOBENCH_TEST_CLI "" CACHE FILEPATH "torsobench executable for test_io (default: this build's)")
if(TORSOBENCH_TEST_CLI)
  set(TB_TEST_CLI "${TORSOBENCH_TEST_CLI}")
else()
  set(TB_TEST_CLI "$<TARGET_FILE:torsobench>")
  add_dependencies(test_io torsobench)
endif()
target_compile_definitions(test_io PRIVATE TORSOBENCH_CLI="${TB_TEST_CLI}"
                           TORSOBENCH_FUZZ_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions")

# The fuzz targets' code, each under its own entry name, replaying tests/fuzz/regressions/.
set(TB_FUZZ_TARGETS ply yaml text image deflate)
set(TB_FUZZ_SOURCES)
foreach(t ${TB_FUZZ_TARGETS})
  list(APPEND TB_FUZZ_SOURCES fuzz/fuzz_${t}.cpp)
  set_source_files_properties(fuzz/fuzz_${t}.cpp PROPERTIES COMPILE_DEFINITIONS TB_FUZZ_ENTRY=fuzz_${t}_entry)
endforeach()
torsobench_test(test_fuzz_regressions io/test_fuzz_regressions.cpp ${TB_FUZZ_SOURCES})
target_link_libraries(test_fuzz_regressions PRIVATE torsobench::scenarios torsobench::reports opencv_core PkgConfig::libdeflate)
target_compile_definitions(test_fuzz_regressions PRIVATE TORSOBENCH_FUZZ_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions")

torsobench_test(test_eval
  eval/test_masks.cpp
  eval/test_summary.cpp
  eval/test_distances.cpp
  eval/test_paired_stats.cpp
  eval/test_breast_volume.cpp
  eval/test_color.cpp)
target_link_libraries(test_eval PRIVATE torsobench::eval)

torsobench_test(test_pipeline
  pipeline/test_cloud.cpp
  pipeline/test_clinical.cpp
  pipeline/test_color_correction.cpp
  pipeline/test_color_transfer.cpp
  pipeline/test_pairing.cpp
  pipeline/test_pose.cpp
  pipeline/test_quality.cpp
  pipeline/test_segmentation.cpp
  pipeline/test_stage_options.cpp
  pipeline/test_stages_on_a_synthetic_patient.cpp
  pipeline/test_view_cache.cpp)
target_link_libraries(test_pipeline PRIVATE torsobench::model torsobench::scenarios torsobench::registration torsobench::cloud torsobench::pairing torsobench::pose torsobench::segmentation
                                            torsobench::eval torsobench::ground_truth)

if(TORSOBENCH_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

torsobench_test(test_ground_truth
  ground_truth/test_motion.cpp
  ground_truth/test_sensor_model.cpp
  ground_truth/test_synth.cpp
  ground_truth/test_variation.cpp
  ground_truth/test_breast_truth.cpp)
target_link_libraries(test_ground_truth PRIVATE torsobench::ground_truth torsobench::eval opencv_imgproc)

torsobench_test(test_registration registration/test_methods.cpp registration/test_core.cpp registration/test_basins.cpp
                registration/test_nanoflann_search.cpp)
target_link_libraries(test_registration PRIVATE torsobench::registration torsobench::eval torsobench::io)
# The search adapter's test includes a PCL header (pcl/search), as the methods' files do.
find_package(PCL 1.13 REQUIRED COMPONENTS common search kdtree)
target_include_directories(test_registration SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(test_registration PRIVATE ${PCL_LIBRARIES})

torsobench_test(test_surface surface/test_surface.cpp)
target_link_libraries(test_surface PRIVATE torsobench::surface)

torsobench_test(test_reports reports/test_results_and_check.cpp reports/test_compare.cpp reports/test_consensus.cpp)
target_link_libraries(test_reports PRIVATE torsobench::reports)

torsobench_test(test_sweep scenarios/test_sweep.cpp scenarios/test_shard_merge.cpp scenarios/test_basins_study.cpp)
target_link_libraries(test_sweep PRIVATE torsobench::sweep torsobench::reports torsobench::ground_truth fmt::fmt)
target_compile_definitions(test_sweep PRIVATE TORSOBENCH_CLI="${TB_TEST_CLI}")
if(NOT TORSOBENCH_TEST_CLI)
  add_dependencies(test_sweep torsobench)
endif()

# The annotation page (`annotate --html`) driven in headless Chromium by a script that needs only
# Python's standard library; it reports skipped (77) where no chromium is installed.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME AnnotatePage.ClickedPicksAndAStrokeSaveFilesThatInspectAccepts
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/test_annotate_page.py
                   --cli ${TB_TEST_CLI} --work ${CMAKE_CURRENT_BINARY_DIR}/annotate_page)
  set_tests_properties(AnnotatePage.ClickedPicksAndAStrokeSaveFilesThatInspectAccepts PROPERTIES
                       LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
