# The surface from the merged model (CGAL's advancing-front reconstruction), apart from the
# other stages because CGAL's Delaunay headers are slow to compile.
add_library(tb_surface surface.cpp)
add_library(torsobench::surface ALIAS tb_surface)
target_include_directories(tb_surface PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tb_surface PUBLIC torsobench::io Eigen3::Eigen PRIVATE CGAL::CGAL)
torsobench_warnings(tb_surface)
