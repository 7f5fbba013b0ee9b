# apps: the `impactfit` CLI: option parsing (CLI11) and printing over the
# pipeline (pipeline/) and fit, data.
add_library(impactfit_cli STATIC case_options.cc report.cc predict.cc check.cc ingest.cc fit_command.cc synthesize.cc extract.cc validate.cc
  sim_options.cc simulate.cc export.cc campaign.cc wave_speed.cc recalibrate.cc bundle.cc design.cc)
target_include_directories(impactfit_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(impactfit_cli
  PUBLIC impactfit_pipeline impactfit_fit impactfit_data impactfit_impact CLI11::CLI11
         nlohmann_json::nlohmann_json
  PRIVATE impactfit_warnings)

add_executable(impactfit main.cc)
target_link_libraries(impactfit PRIVATE impactfit_cli impactfit_warnings)
set_target_properties(impactfit PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
install(TARGETS impactfit RUNTIME DESTINATION bin)
