# dem tests
impactfit_add_test(dem_contact_law_test SOURCES contact_law_test.cc LIBS impactfit_dem)
impactfit_add_test(dem_config_test SOURCES config_test.cc LIBS impactfit_dem)
impactfit_add_test(dem_collision_test SOURCES collision_test.cc LIBS impactfit_dem)
impactfit_add_test(dem_friction_test SOURCES friction_test.cc LIBS impactfit_dem)
impactfit_add_test(dem_system_test SOURCES system_test.cc LIBS impactfit_dem)
impactfit_add_test(impact_confined_test SOURCES impact_confined_test.cc LIBS impactfit_impact)
