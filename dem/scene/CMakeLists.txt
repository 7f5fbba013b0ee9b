# scene: impact-scene geometry and the contact-free packing generator
# (docs/model.md §2.4). Plain data out; no dependency on the DEM engine.
add_library(impactfit_scene
  src/geometry.cc
  src/packing.cc
  src/scene.cc
  src/scene_config.cc)
target_include_directories(impactfit_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(impactfit_scene
  PUBLIC impactfit_core
  PRIVATE impactfit_warnings)
# The packing's force pass runs several pairs per SIMD instruction (#pragma omp
# simd, no OpenMP runtime). The flags change no computed value (no
# -ffast-math); FMA contraction stays off so every SIMD width gives the same
# bits.
target_compile_options(impactfit_scene PRIVATE -fopenmp-simd -fno-math-errno -fno-trapping-math
                                               -ffp-contract=off)
impactfit_install_library(impactfit_scene)
