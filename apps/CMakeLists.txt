# apps: the `impactfit` CLI, thin glue over dem, fit and data.
add_library(impactfit_cli STATIC case_options.cc report.cc predict.cc check.cc ingest.cc fit_command.cc feature_sources.cc synthesize.cc extract.cc validate.cc
  simulation.cc sim_options.cc simulate.cc export.cc campaign.cc campaign_run.cc campaign_plan.cc campaign_schedule.cc
  confined_run.cc wave_speed.cc recalibrate.cc recalibration_report.cc bundle.cc design.cc)
# The MPI runner of `campaign --mpi` only when MPI was found; a stub otherwise.
# An object library, so that only campaign_mpi.cc sees MPI's headers and flags.
if(MPI_C_FOUND)
  add_library(impactfit_campaign_mpi OBJECT campaign_mpi.cc)
  target_include_directories(impactfit_campaign_mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(impactfit_campaign_mpi PRIVATE impactfit_fit impactfit_data impactfit_impact
    CLI11::CLI11 nlohmann_json::nlohmann_json MPI::MPI_C impactfit_warnings)
  target_sources(impactfit_cli PRIVATE $<TARGET_OBJECTS:impactfit_campaign_mpi>)
  target_link_libraries(impactfit_cli PUBLIC $<LINK_ONLY:MPI::MPI_C>)
else()
  target_sources(impactfit_cli PRIVATE campaign_mpi_stub.cc)
endif()
target_include_directories(impactfit_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(impactfit_cli
  PUBLIC impactfit_fit impactfit_data impactfit_impact CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE impactfit_warnings)

add_executable(impactfit main.cc)
target_link_libraries(impactfit PRIVATE impactfit_cli impactfit_warnings)
set_target_properties(impactfit PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
install(TARGETS impactfit RUNTIME DESTINATION bin)
