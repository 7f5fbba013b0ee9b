# data tests
impactfit_add_test(dataset_test SOURCES dataset_test.cc LIBS impactfit_data)
impactfit_add_test(measurement_csv_test SOURCES measurement_csv_test.cc LIBS impactfit_data)
impactfit_add_test(ingest_test SOURCES ingest_test.cc LIBS impactfit_data)
impactfit_add_test(measurement_csv_replay_test SOURCES measurement_csv_replay_test.cc LIBS impactfit_data)
target_compile_definitions(measurement_csv_replay_test PRIVATE
  IMPACTFIT_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../fuzz")
