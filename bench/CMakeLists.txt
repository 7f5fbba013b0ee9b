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
# The engine on the paper's own scene (T01 at the paper preset), built as
# `impactfit simulate` builds it (the pipeline's plan), without the CLI.
impactfit_add_bench(paper_scene_bench SOURCES paper_scene_bench.cc LIBS impactfit_pipeline)

# The resolution study: the table logic is a pure library
# (tests/bench/resolution_table_test.cc), the study a library over the
# pipeline's simulation plan and run so that its smoke test can call it.
add_library(impactfit_resolution_table STATIC resolution_table.cc)
target_include_directories(impactfit_resolution_table PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(impactfit_resolution_table PRIVATE impactfit_core impactfit_warnings)
add_library(impactfit_resolution_study STATIC resolution_study.cc)
# impactfit_pipeline is public: the study's config takes its cost defaults from
# pipeline/campaign_plan.h (DefaultPlanOptions), as `campaign --plan` does.
target_link_libraries(impactfit_resolution_study PUBLIC impactfit_resolution_table impactfit_pipeline
  PRIVATE impactfit_warnings)
impactfit_add_bench(resolution_study SOURCES resolution_study_main.cc
  LIBS impactfit_resolution_study impactfit_core CLI11::CLI11)

# The machine's own 2-thread ceiling (trivially parallel work), to read
# dem_bench's speed-up against.
impactfit_add_bench(scaling_probe SOURCES scaling_probe.cc LIBS OpenMP::OpenMP_CXX)

# The sequential design measured on DEM records (docs/next-cases.md).
impactfit_add_bench(design_study SOURCES design_study.cc LIBS impactfit_pipeline CLI11::CLI11)
