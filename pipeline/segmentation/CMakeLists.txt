add_library(tb_segmentation arms.cpp segmentation.cpp torso_limits.cpp vertical_cut.cpp)
    add_library(torsobench::segmentation ALIAS tb_segmentation)
        target_include_directories(tb_segmentation PUBLIC ${PROJECT_SOURCE_DIR})
            target_link_libraries(tb_segmentation PUBLIC torsobench::pose opencv_core
                                      Eigen3::Eigen PRIVATE opencv_imgproc fmt::fmt)
                torsobench_warnings(tb_segmentation)
