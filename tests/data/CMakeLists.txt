# data tests
impactfit_add_test(fit_result_file_test SOURCES fit_result_file_test.cc LIBS impactfit_data impactfit_fit)
