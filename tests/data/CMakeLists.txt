impactfit_add_test(coefficient_file_test SOURCES coefficient_file_test.cc
  LIBS impactfit_data nlohmann_json::nlohmann_json)
impactfit_add_test(campaign_file_test SOURCES campaign_file_test.cc LIBS impactfit_data)
impactfit_add_test(wave_speed_file_test SOURCES wave_speed_file_test.cc LIBS impactfit_data)
impactfit_add_test(features_csv_test SOURCES features_csv_test.cc LIBS impactfit_data)
impactfit_add_test(dataset_test SOURCES dataset_test.cc LIBS impactfit_data)
target_compile_definitions(dataset_test PRIVATE IMPACTFIT_SOURCE_DATA_DIR="${IMPACTFIT_SOURCE_DATA_DIR}")
impactfit_add_test(measurement_csv_test SOURCES measurement_csv_test.cc LIBS impactfit_data)
impactfit_add_test(ingest_test SOURCES ingest_test.cc LIBS impactfit_data)
impactfit_add_test(measurement_csv_replay_test SOURCES measurement_csv_replay_test.cc LIBS impactfit_data)
target_compile_definitions(measurement_csv_replay_test PRIVATE
  IMPACTFIT_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../fuzz")
impactfit_add_test(dataset_foreign_test SOURCES dataset_foreign_test.cc LIBS impactfit_data)
if(TARGET HDF5::HDF5)
  target_link_libraries(dataset_foreign_test PRIVATE HDF5::HDF5)
else()
  target_include_directories(dataset_foreign_test SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
  target_link_libraries(dataset_foreign_test PRIVATE ${HDF5_C_LIBRARIES})
endif()
impactfit_add_test(fit_result_file_test SOURCES fit_result_file_test.cc LIBS impactfit_data impactfit_fit)
impactfit_add_test(particle_export_test SOURCES particle_export_test.cc LIBS impactfit_data)
impactfit_add_test(design_curve_test SOURCES design_curve_test.cc LIBS impactfit_data)
impactfit_add_test(atomic_file_test SOURCES atomic_file_test.cc LIBS impactfit_data)
impactfit_add_test(atomic_file_fault_test SOURCES atomic_file_fault_test.cc LIBS impactfit_data)
impactfit_add_test(coefficient_file_keys_test SOURCES coefficient_file_keys_test.cc
  LIBS impactfit_data nlohmann_json::nlohmann_json)
impactfit_add_test(dem_recorder_test SOURCES dem_recorder_test.cc LIBS impactfit_data)
impactfit_add_test(campaign_index_test SOURCES campaign_index_test.cc LIBS impactfit_data)
# A dataset written by `impactfit simulate` (and one ingested from its CSV
# export), read with h5py against the layout of docs/dataset-format.md.
find_program(IMPACTFIT_SCHEMA_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(IMPACTFIT_SCHEMA_PYTHON3)
  add_test(NAME DatasetSchema.H5pyReadsTheDocumentedLayout
           COMMAND "${IMPACTFIT_SCHEMA_PYTHON3}" "${CMAKE_CURRENT_SOURCE_DIR}/dataset_schema_test.py"
                   "$<TARGET_FILE:impactfit>" "${PROJECT_SOURCE_DIR}/docs/dataset-format.md"
                   "${CMAKE_CURRENT_BINARY_DIR}/dataset_schema_test")
  set_tests_properties(DatasetSchema.H5pyReadsTheDocumentedLayout PROPERTIES LABELS fast)
endif()
