# Metrics only: pure functions on plain types, no file I/O.
add_library(tb_eval
  breast_volume.cpp
  color.cpp
  masks.cpp
  pose_hits.cpp
  distances.cpp
  footprint.cpp
  mesh_distance.cpp
  nearest.cpp
  paired_stats.cpp
  basin_stats.cpp
  rigid_align.cpp
  summary.cpp
  transform_error.cpp)
add_library(torsobench::eval ALIAS tb_eval)
target_include_directories(tb_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tb_eval PUBLIC Eigen3::Eigen opencv_core PRIVATE CGAL::CGAL OpenMP::OpenMP_CXX)
torsobench_warnings(tb_eval)
