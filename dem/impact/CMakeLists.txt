# impact: an impact scene (scene/) set up for the engine (dem/) at t = 0.
add_library(impactfit_impact src/impact_setup.cc src/impact_run.cc src/presets.cc
  src/confined_test.cc)
target_include_directories(impactfit_impact PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(impactfit_impact
  PUBLIC impactfit_dem impactfit_scene
  PRIVATE impactfit_warnings)
impactfit_install_library(impactfit_impact)
