# Benchmark programs (speed against error). Binaries go to build/bin.
function(impactfit_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} impactfit_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endfunction()

impactfit_add_bench(loading_function_bench SOURCES loading_function_bench.cc
  LIBS impactfit_fit impactfit_data benchmark::benchmark)
impactfit_add_bench(fit_bench SOURCES fit_bench.cc LIBS impactfit_fit impactfit_data)

impactfit_add_bench(packing_bench SOURCES packing_bench.cc LIBS impactfit_scene)
impactfit_add_bench(dem_bench SOURCES dem_bench.cc LIBS impactfit_dem impactfit_data)
