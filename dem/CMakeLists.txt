# dem: the particle engine (issue 3): particles (SoA), linear contact law,
# walls, neighbour search, integrator, probes. Knows nothing of files or fits.
add_library(impactfit_dem
  src/config.cc
  src/engine.cc
  src/packing.cc)
target_include_directories(impactfit_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(impactfit_dem
  PUBLIC impactfit_core OpenMP::OpenMP_CXX
  PRIVATE impactfit_warnings)
