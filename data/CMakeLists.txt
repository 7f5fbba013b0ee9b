# data: the only module that reads or writes files (JSON coefficient files,
# CSV campaigns and curves, HDF5 datasets). Also holds the packaged data files
# (coefficients/, campaigns/).
add_library(impactfit_data
  src/atomic_file.cc
  src/campaign_file.cc
  src/case_table.cc
  src/coefficient_file.cc
  src/cross_validation_csv.cc
  src/fit_result_file.cc
  src/curve_csv.cc
  src/features_csv.cc
  src/folder_lock.cc
  src/dataset.cc
  src/dem_recorder.cc
  src/hdf5_util.cc
  src/ingest.cc
  src/measurement_csv.cc
  src/measurement_meta.cc
  src/paths.cc
  src/particle_export.cc
  src/campaign_index.cc
  src/wave_speed_file.cc
  src/text_table.cc)
target_include_directories(impactfit_data PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(impactfit_data
  PUBLIC impactfit_core impactfit_fit impactfit_dem
  PRIVATE impactfit_warnings nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
# HDF5 stays private: public headers leak no HDF5 type. The high-level
# library (hdf5_hl) gives the dimension scales (H5DS). The installed package
# names HDF5's C libraries by path, so that a consumer needs neither FindHDF5
# nor the C language enabled.
if(TARGET HDF5::HDF5)
  target_link_libraries(impactfit_data PRIVATE $<BUILD_INTERFACE:HDF5::HDF5>)
else()
  target_include_directories(impactfit_data SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
  target_link_libraries(impactfit_data PRIVATE "$<BUILD_INTERFACE:${HDF5_C_LIBRARIES}>")
  target_compile_definitions(impactfit_data PRIVATE ${HDF5_DEFINITIONS})
endif()
target_link_libraries(impactfit_data PRIVATE "$<BUILD_INTERFACE:${HDF5_C_HL_LIBRARIES};${HDF5_HL_LIBRARIES}>")
target_link_libraries(impactfit_data INTERFACE
  "$<INSTALL_INTERFACE:${HDF5_C_HL_LIBRARIES};${HDF5_HL_LIBRARIES};${HDF5_C_LIBRARIES}>")
impactfit_install_library(impactfit_data)
