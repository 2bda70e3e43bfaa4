# Scenario files (S1-S4.yaml, thesis table 5.3) and their typed reader; the sweep runner joins.
add_library(tb_scenarios scenario.cpp)
add_library(torsobench::scenarios ALIAS tb_scenarios)
target_include_directories(tb_scenarios PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(tb_scenarios PRIVATE TORSOBENCH_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(tb_scenarios PUBLIC torsobench::io PRIVATE yaml-cpp)
torsobench_warnings(tb_scenarios)
