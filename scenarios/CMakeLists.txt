# Scenario files (S1-S4.yaml, thesis table 5.3) and their typed reader; the sweep runner joins.
add_library(tb_scenarios scenario.cpp sweep.cpp shard.cpp)
add_library(torsobench::scenarios ALIAS tb_scenarios)
target_include_directories(tb_scenarios PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(tb_scenarios PRIVATE TORSOBENCH_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(tb_scenarios PUBLIC torsobench::io torsobench::model PRIVATE yaml-cpp fmt::fmt)
torsobench_warnings(tb_scenarios)

# The sweep runner: patients x scenarios x methods into results.csv.
add_library(tb_sweep runner.cpp cell_columns.cpp patient_context.cpp run_folder.cpp merge.cpp basins_study.cpp)
add_library(torsobench::sweep ALIAS tb_sweep)
target_include_directories(tb_sweep PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(tb_sweep PRIVATE TORSOBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(tb_sweep PUBLIC torsobench::model torsobench::scenarios
                      PRIVATE torsobench::reports torsobench::registration torsobench::eval
                      torsobench::io fmt::fmt OpenMP::OpenMP_CXX)
torsobench_warnings(tb_sweep)
