# 3D data generation (thesis §4.4). The statistical outlier removal is PCL's algorithm on
# nanoflann (outlier_removal.cpp), so nothing here includes PCL.
add_library(tb_cloud color_depth.cpp color_transfer.cpp depth_filters.cpp outlier_removal.cpp point_cloud.cpp)
add_library(torsobench::cloud ALIAS tb_cloud)
target_include_directories(tb_cloud PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tb_cloud PUBLIC torsobench::io opencv_core Eigen3::Eigen
                      PRIVATE torsobench::eval opencv_imgproc OpenMP::OpenMP_CXX)
torsobench_warnings(tb_cloud)
