// SIMD clones shared by the DEM engine and the packing generator.
#pragma once

// AVX2/AVX-512 clones with run-time dispatch (GCC). Clang 14 cannot clone
// function templates, so a clang build (the fuzz build) uses one baseline
// version. The results are the same bits on every path as long as the file
// is compiled with -ffp-contract=off (no FMA; sqrt and division are
// correctly rounded).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define IMPACTFIT_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define IMPACTFIT_SIMD_CLONES
#endif
