impactfit_add_test(loading_function_test SOURCES loading_function_test.cc
  LIBS impactfit_fit impactfit_data Ceres::ceres)
impactfit_add_test(validity_test SOURCES validity_test.cc LIBS impactfit_fit impactfit_data)
impactfit_add_test(validation_test SOURCES validation_test.cc LIBS impactfit_fit impactfit_data)
impactfit_add_test(signal_test SOURCES signal_test.cc LIBS impactfit_fit)
