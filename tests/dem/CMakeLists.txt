# dem tests
impactfit_add_test(dem_contact_law_test SOURCES contact_law_test.cc LIBS impactfit_dem)
impactfit_add_test(dem_config_test SOURCES config_test.cc LIBS impactfit_dem)
impactfit_add_test(dem_collision_test SOURCES collision_test.cc LIBS impactfit_dem)
impactfit_add_test(dem_friction_test SOURCES friction_test.cc LIBS impactfit_dem)
impactfit_add_test(dem_system_test SOURCES system_test.cc LIBS impactfit_dem)
impactfit_add_test(dem_block_balance_test SOURCES block_balance_test.cc LIBS impactfit_dem_internal)
impactfit_add_test(impact_confined_test SOURCES impact_confined_test.cc LIBS impactfit_impact)
# The engine's pinned bits hold for the optimised build only (the sanitizer
# build compiles with -O1 and other instrumentation).
if(NOT IMPACTFIT_SANITIZE)
  impactfit_add_test(dem_engine_golden_test SOURCES engine_golden_test.cc LIBS impactfit_dem)
endif()
