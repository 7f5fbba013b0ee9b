# fit: the loading function (Eqs. 1-24), validity domain, feature extraction
# and Ceres fits. Knows nothing of particles or file formats.
add_library(impactfit_fit
  src/coefficients.cc
  src/features.cc
  src/features_extract.cc
  src/loading_function.cc
  src/validity.cc)
target_include_directories(impactfit_fit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(impactfit_fit
  PUBLIC impactfit_core
  PRIVATE impactfit_warnings Eigen3::Eigen)
