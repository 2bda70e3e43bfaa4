# 3D data generation (thesis §4.4). outlier_removal.cpp is the one translation unit that
# includes PCL here (PCL headers compile slowly).
find_package(PCL 1.13 REQUIRED COMPONENTS common search kdtree filters)
add_library(tb_cloud color_depth.cpp depth_filters.cpp outlier_removal.cpp point_cloud.cpp)
add_library(torsobench::cloud ALIAS tb_cloud)
target_include_directories(tb_cloud PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(tb_cloud SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(tb_cloud PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(tb_cloud PUBLIC torsobench::io opencv_core Eigen3::Eigen
                      PRIVATE torsobench::eval opencv_imgproc OpenMP::OpenMP_CXX ${PCL_LIBRARIES})
torsobench_warnings(tb_cloud)
