# Registration (thesis §4.5): the registry, keypoints, the lateral-view registration, and the
# methods, one file each under methods/ (globbed, so that a new method is its file plus its line
# in methods.def; pcl_methods.cpp holds the thesis's five in one slow PCL translation unit).
find_package(PCL 1.13 REQUIRED COMPONENTS common search kdtree features registration)
file(GLOB TB_METHOD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/methods/*.cpp)
add_library(tb_registration keypoints.cpp registry.cpp scoring.cpp view_registration.cpp
            core/icp_core.cpp core/chain_parts.cpp core/local_geometry.cpp core/yaml_methods.cpp pair_files.cpp basins.cpp ${TB_METHOD_SOURCES})
add_library(torsobench::registration ALIAS tb_registration)
target_include_directories(tb_registration PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(tb_registration SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(tb_registration PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(tb_registration PUBLIC torsobench::cloud torsobench::segmentation Eigen3::Eigen
                      PRIVATE torsobench::eval torsobench::io yaml-cpp fmt::fmt OpenMP::OpenMP_CXX CGAL::CGAL ${PCL_LIBRARIES})
# The YAML methods beside the C++ ones (TORSOBENCH_METHOD_DIR overrides it at run time).
target_compile_definitions(tb_registration PRIVATE TORSOBENCH_METHOD_DIR="${CMAKE_CURRENT_SOURCE_DIR}/methods")
torsobench_warnings(tb_registration)
