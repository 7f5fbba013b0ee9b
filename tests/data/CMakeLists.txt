# data tests
impactfit_add_test(dataset_test SOURCES dataset_test.cc LIBS impactfit_data)
