# data: the only module that reads or writes files (JSON coefficient files,
# CSV campaigns and curves, HDF5 datasets). Also holds the packaged data files
# (coefficients/, campaigns/).
add_library(impactfit_data
  src/atomic_file.cc
  src/campaign_file.cc
  src/coefficient_file.cc
  src/fit_result_file.cc
  src/curve_csv.cc
  src/paths.cc
  src/text_table.cc)
target_include_directories(impactfit_data PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(impactfit_data
  PUBLIC impactfit_core impactfit_fit
  PRIVATE impactfit_warnings nlohmann_json::nlohmann_json)
