# benchmarks
add_executable(fit_bench fit_bench.cc)
target_link_libraries(fit_bench PRIVATE impactfit_fit impactfit_data impactfit_warnings)
set_target_properties(fit_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
