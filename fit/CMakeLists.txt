# fit: the loading function (Eqs. 1-24), validity domain, feature extraction
# and Ceres fits. Knows nothing of particles or file formats.
# Ceres is included by law_fits.cc and decay_fit.cc only (slow headers).
add_library(impactfit_fit
  src/coefficients.cc
  src/decay_fit.cc
  src/features.cc
  src/fit_report.cc
  src/law_fits.cc
  src/loading_function.cc
  src/student_t.cc
  src/synthetic_features.cc
  src/validity.cc)
target_include_directories(impactfit_fit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(impactfit_fit
  PUBLIC impactfit_core
  PRIVATE impactfit_warnings Ceres::ceres)
