# dem: the particle engine: particles (SoA), linear contact law,
# walls, neighbour search, integrator, probes. Knows nothing of files or fits.
# The engine's sources, one job each (dem/src/engine_core.h lists them).
add_library(impactfit_dem
  src/config.cc
  src/block_balance.cc
  src/engine.cc
  src/engine_setup.cc
  src/neighbour_list.cc
  src/reorder.cc
  src/pair_forces.cc
  src/gather_integrate.cc
  src/wall_contacts.cc
  src/probes.cc
  src/stepping.cc
  src/avx512_kernels.cc
  src/packing.cc)
target_include_directories(impactfit_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(impactfit_dem
  PUBLIC impactfit_core OpenMP::OpenMP_CXX
  PRIVATE impactfit_warnings)
# The engine's private headers (dem/src), for the tests of its internals.
add_library(impactfit_dem_internal INTERFACE)
target_include_directories(impactfit_dem_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(impactfit_dem_internal INTERFACE impactfit_dem)
# The force pass evaluates the contact law on several contacts per SIMD
# instruction (#pragma omp simd). For GCC to if-convert the branch-free kernel
# it must know that sqrt need not set errno and that floating-point operations
# do not trap; neither flag changes any computed value (no -ffast-math). FMA
# contraction is kept off so that every SIMD width gives the same bits.
target_compile_options(impactfit_dem PRIVATE -fno-math-errno -fno-trapping-math -ffp-contract=off)

# Scene geometry and packing.
add_subdirectory(scene)
add_subdirectory(impact)
impactfit_install_library(impactfit_dem)
