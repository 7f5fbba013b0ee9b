# fit tests
impactfit_add_test(features_extract_test
  SOURCES features_extract_test.cc
  LIBS impactfit_fit impactfit_data)
impactfit_add_test(features_extract_sweep_test
  SOURCES features_extract_sweep_test.cc
  LIBS impactfit_fit impactfit_data
  LABELS slow)
