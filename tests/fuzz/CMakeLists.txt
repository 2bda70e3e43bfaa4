# libFuzzer targets (TORSOBENCH_FUZZ=ON, clang only): scripts/fuzz.sh builds and runs them.
# Only the loaders and what they need are compiled here, instrumented, so that this build stays
# a minute's work instead of the whole project's PCL code.
set(TB_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)

function(torsobench_fuzz name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE torsobench::io)
  target_compile_options(${name} PRIVATE ${TB_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${TB_FUZZ_FLAGS})
endfunction()

torsobench_fuzz(fuzz_ply fuzz_ply.cpp)
torsobench_fuzz(fuzz_text fuzz_text.cpp)
torsobench_fuzz(fuzz_image fuzz_image.cpp)
target_link_libraries(fuzz_image PRIVATE opencv_core)
torsobench_fuzz(fuzz_deflate fuzz_deflate.cpp)
target_link_libraries(fuzz_deflate PRIVATE opencv_core PkgConfig::libdeflate)
torsobench_fuzz(fuzz_yaml fuzz_yaml.cpp
  ${PROJECT_SOURCE_DIR}/scenarios/scenario.cpp
  ${PROJECT_SOURCE_DIR}/pipeline/model/clinical.cpp
  ${PROJECT_SOURCE_DIR}/reports/check.cpp
  ${PROJECT_SOURCE_DIR}/reports/results.cpp
  ${PROJECT_SOURCE_DIR}/reports/consensus.cpp
  ${PROJECT_SOURCE_DIR}/reports/csv.cpp)
target_link_libraries(fuzz_yaml PRIVATE torsobench::eval yaml-cpp fmt::fmt)
target_compile_definitions(fuzz_yaml PRIVATE TORSOBENCH_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")

# The seed corpora's maker (an ordinary program): files of a generated patient, reduced and
# written in every encoding the readers take.
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_include_directories(fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_seeds PRIVATE torsobench::io opencv_core opencv_imgcodecs)
