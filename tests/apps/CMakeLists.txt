impactfit_add_test(cli_test SOURCES cli_test.cc LIBS impactfit_data nlohmann_json::nlohmann_json)
target_compile_definitions(cli_test PRIVATE IMPACTFIT_BIN="$<TARGET_FILE:impactfit>")
add_dependencies(cli_test impactfit)
impactfit_add_test(simulation_test SOURCES simulation_test.cc LIBS impactfit_pipeline)
impactfit_add_test(sim_cli_test SOURCES sim_cli_test.cc LIBS impactfit_data nlohmann_json::nlohmann_json)
target_compile_definitions(sim_cli_test PRIVATE IMPACTFIT_BIN="$<TARGET_FILE:impactfit>"
  IMPACTFIT_TEST_HAVE_MPI=$<BOOL:${MPI_C_FOUND}>)
add_dependencies(sim_cli_test impactfit)
impactfit_add_test(sim_cli_slow_test SOURCES sim_cli_slow_test.cc
  LIBS impactfit_data nlohmann_json::nlohmann_json LABELS slow)
target_compile_definitions(sim_cli_slow_test PRIVATE IMPACTFIT_BIN="$<TARGET_FILE:impactfit>")
add_dependencies(sim_cli_slow_test impactfit)
impactfit_add_test(wave_speed_cli_test SOURCES wave_speed_cli_test.cc LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(wave_speed_cli_test PRIVATE IMPACTFIT_BIN="$<TARGET_FILE:impactfit>")
add_dependencies(wave_speed_cli_test impactfit)
impactfit_add_test(recalibration_chain_test SOURCES recalibration_chain_test.cc LIBS impactfit_pipeline
  LABELS long_under_sanitizers)
impactfit_add_test(recalibration_chain_slow_test SOURCES recalibration_chain_test.cc LIBS impactfit_pipeline
  LABELS slow)
target_compile_definitions(recalibration_chain_slow_test PRIVATE IMPACTFIT_CHAIN_SLOW=1)
impactfit_add_test(recalibrate_cli_test SOURCES recalibrate_cli_test.cc LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(recalibrate_cli_test PRIVATE IMPACTFIT_BIN="$<TARGET_FILE:impactfit>")
add_dependencies(recalibrate_cli_test impactfit)
impactfit_add_test(campaign_schedule_test SOURCES campaign_schedule_test.cc LIBS impactfit_pipeline)
impactfit_add_test(campaign_jobs_test SOURCES campaign_jobs_test.cc LIBS impactfit_pipeline impactfit_data)
# `campaign --mpi` under mpirun, only when CMake found MPI (IMPACTFIT_MPI=ON).
if(MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
  set(_mpiexec_flags "")
  execute_process(COMMAND ${MPIEXEC_EXECUTABLE} --version OUTPUT_VARIABLE _mpiexec_version
                  ERROR_QUIET RESULT_VARIABLE _mpiexec_result)
  if(_mpiexec_version MATCHES "Open MPI|OpenRTE")
    # As root (CI containers) Open MPI refuses to start without this; 3 ranks on 2 cores.
    set(_mpiexec_flags "--allow-run-as-root --oversubscribe")
  endif()
  impactfit_add_test(campaign_mpi_test SOURCES campaign_mpi_test.cc LIBS impactfit_data LABELS slow)
  target_compile_definitions(campaign_mpi_test PRIVATE IMPACTFIT_BIN="$<TARGET_FILE:impactfit>"
    MPIEXEC="${MPIEXEC_EXECUTABLE}" MPIEXEC_FLAGS="${_mpiexec_flags}")
  add_dependencies(campaign_mpi_test impactfit)
endif()
impactfit_add_test(confined_run_test SOURCES confined_run_test.cc LIBS impactfit_pipeline)
impactfit_add_test(lab_example_cli_test SOURCES lab_example_cli_test.cc
  LIBS impactfit_data nlohmann_json::nlohmann_json)
target_compile_definitions(lab_example_cli_test PRIVATE IMPACTFIT_BIN="$<TARGET_FILE:impactfit>")
add_dependencies(lab_example_cli_test impactfit)
impactfit_add_test(fig6_trends_slow_test SOURCES fig6_trends_slow_test.cc
  LIBS impactfit_data nlohmann_json::nlohmann_json LABELS slow)
target_compile_definitions(fig6_trends_slow_test PRIVATE IMPACTFIT_BIN="$<TARGET_FILE:impactfit>")
add_dependencies(fig6_trends_slow_test impactfit)
impactfit_add_test(campaign_plan_cli_test SOURCES campaign_plan_cli_test.cc
  LIBS impactfit_data nlohmann_json::nlohmann_json)
target_compile_definitions(campaign_plan_cli_test PRIVATE IMPACTFIT_BIN="$<TARGET_FILE:impactfit>")
add_dependencies(campaign_plan_cli_test impactfit)
impactfit_add_test(data_safety_cli_test SOURCES data_safety_cli_test.cc
  LIBS impactfit_data nlohmann_json::nlohmann_json)
target_compile_definitions(data_safety_cli_test PRIVATE IMPACTFIT_BIN="$<TARGET_FILE:impactfit>")
add_dependencies(data_safety_cli_test impactfit)
impactfit_add_test(recalibration_verdict_test SOURCES recalibration_verdict_test.cc LIBS impactfit_pipeline)
impactfit_add_test(recalibration_records_test SOURCES recalibration_records_test.cc LIBS impactfit_pipeline impactfit_data
  LABELS slow)
impactfit_add_test(predict_batch_cli_test SOURCES predict_batch_cli_test.cc
  LIBS impactfit_data nlohmann_json::nlohmann_json)
target_compile_definitions(predict_batch_cli_test PRIVATE IMPACTFIT_BIN="$<TARGET_FILE:impactfit>")
add_dependencies(predict_batch_cli_test impactfit)
impactfit_add_test(design_cli_test SOURCES design_cli_test.cc LIBS impactfit_data)
target_compile_definitions(design_cli_test PRIVATE IMPACTFIT_BIN="$<TARGET_FILE:impactfit>")
impactfit_add_test(cli_conventions_test SOURCES cli_conventions_test.cc LIBS impactfit_data nlohmann_json::nlohmann_json)
target_compile_definitions(cli_conventions_test PRIVATE IMPACTFIT_BIN="$<TARGET_FILE:impactfit>")
add_dependencies(cli_conventions_test impactfit)
impactfit_add_test(adaptive_cli_test SOURCES adaptive_cli_test.cc LIBS impactfit_data LABELS slow)
target_compile_definitions(adaptive_cli_test PRIVATE IMPACTFIT_BIN="$<TARGET_FILE:impactfit>")
add_dependencies(adaptive_cli_test impactfit)
