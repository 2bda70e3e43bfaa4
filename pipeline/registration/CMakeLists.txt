# Registration (thesis §4.5): the method registry, the PCL methods (pcl_methods.cpp, one slow
# translation unit), one file per further method.
find_package(PCL 1.13 REQUIRED COMPONENTS common search kdtree features registration)
add_library(tb_registration keypoints.cpp registry.cpp view_registration.cpp pcl_methods.cpp symmetric_icp.cpp)
add_library(torsobench::registration ALIAS tb_registration)
target_include_directories(tb_registration PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(tb_registration SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(tb_registration PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(tb_registration PUBLIC torsobench::cloud torsobench::segmentation Eigen3::Eigen
                      PRIVATE torsobench::eval OpenMP::OpenMP_CXX CGAL::CGAL ${PCL_LIBRARIES})
torsobench_warnings(tb_registration)
