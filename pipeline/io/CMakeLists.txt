add_library(tb_io
  annotations.cpp
  calibration.cpp
  camera_model.cpp
  dataset.cpp
  deflate.cpp
  errors.cpp
  frame_truth.cpp
  frames.cpp
  images.cpp
  inspect.cpp
  landmarks.cpp
  foreign_files.cpp
  layouts.cpp
  patient.cpp
  ply.cpp
  transform_io.cpp
  yaml_util.cpp)
add_library(torsobench::io ALIAS tb_io)
target_include_directories(tb_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tb_io
  PUBLIC Eigen3::Eigen opencv_core yaml-cpp
  PRIVATE opencv_imgcodecs opencv_imgproc PkgConfig::libdeflate OpenMP::OpenMP_CXX)
torsobench_warnings(tb_io)
