# Table writers (CSV), thesis-layout tables; figures and the report join here.
add_library(tb_reports annotation_page.cpp annotation_page_template.cpp basins_report.cpp check.cpp compare.cpp consensus.cpp csv.cpp gnuplot.cpp plot.cpp pose_summary.cpp report.cpp report_render.cpp report_sections.cpp report_thesis.cpp results.cpp thesis_reference.cpp)
add_library(torsobench::reports ALIAS tb_reports)
target_include_directories(tb_reports PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tb_reports PUBLIC torsobench::eval PRIVATE torsobench::io torsobench::pose torsobench::model torsobench::registration yaml-cpp OpenMP::OpenMP_CXX fmt::fmt opencv_core opencv_imgproc opencv_imgcodecs)
torsobench_warnings(tb_reports)
target_compile_definitions(tb_reports PRIVATE TORSOBENCH_REFERENCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/thesis_reference")
