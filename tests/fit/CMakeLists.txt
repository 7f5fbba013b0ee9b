# fit tests
impactfit_add_test(student_t_test SOURCES student_t_test.cc LIBS impactfit_fit)
impactfit_add_test(law_residuals_test SOURCES law_residuals_test.cc LIBS impactfit_fit Ceres::ceres)
impactfit_add_test(law_fits_test SOURCES law_fits_test.cc LIBS impactfit_fit impactfit_data)
impactfit_add_test(law_fits_coverage_test SOURCES law_fits_coverage_test.cc LIBS impactfit_fit impactfit_data)
impactfit_add_test(decay_fit_test SOURCES decay_fit_test.cc LIBS impactfit_fit impactfit_data)
impactfit_add_test(law_fits_bootstrap_test SOURCES law_fits_bootstrap_test.cc LIBS impactfit_fit impactfit_data
                   LABELS slow)
