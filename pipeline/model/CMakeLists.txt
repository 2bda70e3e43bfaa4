# The model stage and the per-patient reconstruction that strings the stages together.
add_library(tb_model annotate.cpp clinical.cpp color_correction.cpp quality.cpp reconstruct.cpp reference_eval.cpp segmentation_eval.cpp stage_options.cpp)
add_library(torsobench::model ALIAS tb_model)
target_include_directories(tb_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tb_model PUBLIC torsobench::surface torsobench::registration torsobench::cloud torsobench::segmentation
                      torsobench::pose torsobench::eval PRIVATE OpenMP::OpenMP_CXX yaml-cpp fmt::fmt)
torsobench_warnings(tb_model)
