# pipeline: the work the commands do, callable without the command line:
# simulation plan/run -> dataset, the campaign (ledger, schedule, plan, local
# and MPI runners), the confined-test presets, datasets -> per-case records,
# and the recalibration steps (campaign -> features -> fits -> validation ->
# report). Links dem (impact/, scene/), fit and data; `apps/` parses options
# and prints, `bench/` links it directly.
add_library(impactfit_pipeline STATIC
  src/adaptive.cc
  src/campaign.cc
  src/campaign_plan.cc
  src/campaign_run.cc
  src/campaign_schedule.cc
  src/confined_run.cc
  src/feature_sources.cc
  src/option_values.cc
  src/recalibration.cc
  src/recalibration_report.cc
  src/run_options.cc
  src/run_record.cc
  src/simulation.cc)
target_include_directories(impactfit_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(impactfit_pipeline
  PUBLIC impactfit_fit impactfit_data impactfit_impact nlohmann_json::nlohmann_json
  PRIVATE impactfit_warnings)
# The MPI runner of `campaign --mpi` only when MPI was found; a stub otherwise.
# An object library, so that only campaign_mpi.cc sees MPI's headers and flags.
if(MPI_C_FOUND)
  add_library(impactfit_campaign_mpi OBJECT src/campaign_mpi.cc)
  target_link_libraries(impactfit_campaign_mpi PRIVATE impactfit_fit impactfit_data impactfit_impact
    nlohmann_json::nlohmann_json MPI::MPI_C impactfit_warnings)
  target_include_directories(impactfit_campaign_mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_sources(impactfit_pipeline PRIVATE $<TARGET_OBJECTS:impactfit_campaign_mpi>)
  target_link_libraries(impactfit_pipeline PUBLIC $<LINK_ONLY:MPI::MPI_C>)
else()
  target_sources(impactfit_pipeline PRIVATE src/campaign_mpi_stub.cc)
endif()
