# Table writers (CSV), thesis-layout tables; figures and the report join here.
add_library(tb_reports csv.cpp plot.cpp)
add_library(torsobench::reports ALIAS tb_reports)
target_include_directories(tb_reports PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tb_reports PUBLIC torsobench::eval PRIVATE fmt::fmt opencv_core opencv_imgproc opencv_imgcodecs)
torsobench_warnings(tb_reports)
