# dem: the particle engine: particles (SoA), linear contact law,
# walls, neighbour search, integrator, probes. Knows nothing of files or fits.
add_library(impactfit_dem
  src/config.cc
  src/block_balance.cc
  src/engine.cc
  src/packing.cc)
target_include_directories(impactfit_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(impactfit_dem
  PUBLIC impactfit_core OpenMP::OpenMP_CXX
  PRIVATE impactfit_warnings)
# The force pass evaluates the contact law on several contacts per SIMD
# instruction (#pragma omp simd). For GCC to if-convert the branch-free kernel
# it must know that sqrt need not set errno and that floating-point operations
# do not trap; neither flag changes any computed value (no -ffast-math). FMA
# contraction is kept off so that every SIMD width gives the same bits.
target_compile_options(impactfit_dem PRIVATE -fno-math-errno -fno-trapping-math -ffp-contract=off)

# Scene geometry and packing.
add_subdirectory(scene)
add_subdirectory(impact)
