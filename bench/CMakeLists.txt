# benchmarks
add_executable(dem_bench dem_bench.cc)
target_link_libraries(dem_bench PRIVATE impactfit_dem impactfit_warnings)
set_target_properties(dem_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
