# fit tests
impactfit_add_test(signal_test SOURCES signal_test.cc LIBS impactfit_fit)
