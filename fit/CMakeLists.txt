# fit: the loading function (Eqs. 1-24), validity domain, feature extraction
# and Ceres fits. Knows nothing of particles or file formats.
# Ceres is included by law_fits.cc and decay_fit.cc only (slow headers).
add_library(impactfit_fit
  src/clustered_covariance.cc
  src/coefficients.cc
  src/cross_validation.cc
  src/decay_batch.cc
  src/decay_fit.cc
  src/decay_law_fit.cc
  src/design.cc
  src/features.cc
  src/extract_case.cc
  src/features_extract.cc
  src/fit_report.cc
  src/global_fit.cc
  src/law_fits.cc
  src/loading_function.cc
  src/validation.cc
  src/prediction.cc
  src/prediction_band.cc
  src/signal.cc
  src/student_t.cc
  src/synthetic_features.cc
  src/validity.cc)
target_include_directories(impactfit_fit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(impactfit_fit
  PUBLIC impactfit_core
  PRIVATE impactfit_warnings Ceres::ceres Eigen3::Eigen Boost::headers)

# glibc's libmvec (vector exp/log) for the sampled-curve hot path, x86-64 only.
find_library(IMPACTFIT_LIBMVEC NAMES mvec)
if(IMPACTFIT_LIBMVEC AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_compile_definitions(impactfit_fit PRIVATE IMPACTFIT_HAVE_LIBMVEC=1)
  target_link_libraries(impactfit_fit PRIVATE ${IMPACTFIT_LIBMVEC})
endif()
impactfit_install_library(impactfit_fit)
