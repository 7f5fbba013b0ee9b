# data tests
impactfit_add_test(dataset_test SOURCES dataset_test.cc LIBS impactfit_data)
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
