impactfit_add_test(loading_function_test SOURCES loading_function_test.cc
  LIBS impactfit_fit impactfit_data Ceres::ceres)
impactfit_add_test(validity_test SOURCES validity_test.cc LIBS impactfit_fit impactfit_data)
impactfit_add_test(validation_test SOURCES validation_test.cc LIBS impactfit_fit impactfit_data)
impactfit_add_test(signal_test SOURCES signal_test.cc LIBS impactfit_fit)
impactfit_add_test(student_t_test SOURCES student_t_test.cc LIBS impactfit_fit)
impactfit_add_test(law_residuals_test SOURCES law_residuals_test.cc LIBS impactfit_fit Ceres::ceres)
impactfit_add_test(law_fits_test SOURCES law_fits_test.cc LIBS impactfit_fit impactfit_data)
impactfit_add_test(law_fits_coverage_test SOURCES law_fits_coverage_test.cc LIBS impactfit_fit impactfit_data)
impactfit_add_test(decay_fit_test SOURCES decay_fit_test.cc LIBS impactfit_fit impactfit_data)
impactfit_add_test(law_fits_bootstrap_test SOURCES law_fits_bootstrap_test.cc LIBS impactfit_fit impactfit_data
                   LABELS slow)
impactfit_add_test(features_extract_test
  SOURCES features_extract_test.cc
  LIBS impactfit_fit impactfit_data)
impactfit_add_test(features_extract_sweep_test
  SOURCES features_extract_sweep_test.cc
  LIBS impactfit_fit impactfit_data
  LABELS slow)
impactfit_add_test(extract_case_test SOURCES extract_case_test.cc LIBS impactfit_fit impactfit_data)
impactfit_add_test(cross_validation_test SOURCES cross_validation_test.cc LIBS impactfit_fit impactfit_data)
impactfit_add_test(global_fit_test SOURCES global_fit_test.cc LIBS impactfit_fit impactfit_data)
impactfit_add_test(prediction_band_test SOURCES prediction_band_test.cc LIBS impactfit_fit impactfit_data)
impactfit_add_test(design_test SOURCES design_test.cc LIBS impactfit_fit impactfit_data)
impactfit_add_test(fit_report_test SOURCES fit_report_test.cc LIBS impactfit_fit)
