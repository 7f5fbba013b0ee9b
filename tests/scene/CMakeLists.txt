impactfit_add_test(scene_geometry_test SOURCES geometry_test.cc scene_config_test.cc
  LIBS impactfit_scene)
impactfit_add_test(scene_packing_test SOURCES packing_test.cc scene_test.cc LIBS impactfit_scene)
impactfit_add_test(scene_packing_slow_test SOURCES packing_slow_test.cc LIBS impactfit_scene
  LABELS slow)
