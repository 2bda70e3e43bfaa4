find_package(benchmark REQUIRED)

add_executable(bench_io bench_io.cpp)
target_link_libraries(bench_io PRIVATE tb_test_support benchmark::benchmark)
torsobench_warnings(bench_io)

add_executable(bench_eval bench_eval.cpp)
target_link_libraries(bench_eval PRIVATE tb_test_support torsobench::eval benchmark::benchmark)
torsobench_warnings(bench_eval)

add_executable(bench_synth bench_synth.cpp)
target_link_libraries(bench_synth PRIVATE torsobench::ground_truth benchmark::benchmark)
torsobench_warnings(bench_synth)

add_executable(bench_pose bench_pose.cpp)
target_link_libraries(bench_pose PRIVATE tb_test_support torsobench::pose torsobench::ground_truth benchmark::benchmark OpenMP::OpenMP_CXX)
torsobench_warnings(bench_pose)

add_executable(bench_registration bench_registration.cpp)
target_link_libraries(bench_registration PRIVATE tb_test_support torsobench::registration benchmark::benchmark)
torsobench_warnings(bench_registration)
