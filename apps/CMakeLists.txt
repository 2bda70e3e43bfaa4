add_executable(torsobench
  main.cpp
  cmd_compare.cpp
  cmd_distance.cpp
  cmd_import.cpp
  cmd_inspect.cpp
  cmd_methods.cpp
  cmd_pairs.cpp
  cmd_poses.cpp
  cmd_reconstruct.cpp
  cmd_report.cpp
  cmd_segment.cpp
  cmd_clinical.cpp
  cmd_stages.cpp
  cmd_sweep.cpp
  cmd_synth.cpp)
target_link_libraries(torsobench PRIVATE torsobench::io torsobench::eval torsobench::ground_truth torsobench::pose torsobench::segmentation torsobench::registration torsobench::model torsobench::scenarios torsobench::sweep torsobench::reports opencv_imgproc opencv_imgcodecs CLI11::CLI11 fmt::fmt opencv_core OpenMP::OpenMP_CXX)
torsobench_warnings(torsobench)
