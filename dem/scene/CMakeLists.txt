# scene: impact-scene geometry and the contact-free packing generator
# (issue 4, item 1). Plain data out; no dependency on the DEM engine.
add_library(impactfit_scene
  src/geometry.cc
  src/packing.cc
  src/scene.cc
  src/scene_config.cc)
target_include_directories(impactfit_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(impactfit_scene
  PUBLIC impactfit_core
  PRIVATE impactfit_warnings)
