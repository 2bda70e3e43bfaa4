# Reference data and the synthetic patient generator.
add_library(tb_ground_truth
  body_params.cpp
  color_model.cpp
  kinect_model.cpp
  motion.cpp
  body_mesh_util.cpp
  phantom.cpp
  phantom_limbs.cpp
  preview.cpp
  render.cpp
  synth.cpp
  variation.cpp)
add_library(torsobench::ground_truth ALIAS tb_ground_truth)
target_include_directories(tb_ground_truth PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tb_ground_truth
  PUBLIC torsobench::io Eigen3::Eigen opencv_core
  PRIVATE opencv_imgproc OpenMP::OpenMP_CXX)
torsobench_warnings(tb_ground_truth)
