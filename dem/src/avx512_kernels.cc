// The engine's AVX-512 kernels (avx512_kernels.h): compiled for x86-64 with
// GCC or Clang, each function for its own target, chosen at run time when
// the CPU has AVX-512 F/VL/BW (Avx512Available); stubs elsewhere.
#include "avx512_kernels.h"

#if defined(__GNUC__) && defined(__x86_64__)
#define IMPACTFIT_AVX512_KERNELS 1
#include <immintrin.h>
#endif

#include <algorithm>
#include <cstdlib>

#include "kick_drift.h"

namespace impactfit::dem {

#if IMPACTFIT_AVX512_KERNELS

bool Avx512Available() {
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
         __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("popcnt");
}

__attribute__((target("avx512f,avx512vl,avx512bw,popcnt"))) std::size_t ScanCellRunAvx512(
    std::uint32_t begin, std::uint32_t end, bool later_only, const float* __restrict px,
    const float* __restrict py, const float* __restrict pz, const float* __restrict pr,
    const std::uint32_t* __restrict items, std::uint32_t i, float xi, float yi, float zi, float ri,
    std::uint32_t* __restrict out) {
  const __m512 vx = _mm512_set1_ps(xi), vy = _mm512_set1_ps(yi), vz = _mm512_set1_ps(zi);
  const __m512 vr = _mm512_set1_ps(ri);
  const __m512i vi = _mm512_set1_epi32(static_cast<int>(i));
  std::size_t m = 0;
  for (std::uint32_t k = begin; k < end; k += 16) {
    const std::uint32_t rem = end - k;
    const __mmask16 live = rem >= 16 ? __mmask16{0xFFFF} : static_cast<__mmask16>((1u << rem) - 1u);
    const __m512 dx = _mm512_sub_ps(vx, _mm512_maskz_loadu_ps(live, px + k));
    const __m512 dy = _mm512_sub_ps(vy, _mm512_maskz_loadu_ps(live, py + k));
    const __m512 dz = _mm512_sub_ps(vz, _mm512_maskz_loadu_ps(live, pz + k));
    const __m512 cut = _mm512_add_ps(vr, _mm512_maskz_loadu_ps(live, pr + k));
    const __m512 d2 = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(dx, dx), _mm512_mul_ps(dy, dy)),
                                    _mm512_mul_ps(dz, dz));
    __mmask16 hit = _mm512_mask_cmp_ps_mask(live, d2, _mm512_mul_ps(cut, cut), _CMP_LT_OQ);
    const __m512i slots = _mm512_maskz_loadu_epi32(live, items + k);
    if (later_only) hit = static_cast<__mmask16>(hit & _mm512_cmpgt_epu32_mask(slots, vi));
    _mm512_storeu_si512(out + m, _mm512_maskz_compress_epi32(hit, slots));
    m += static_cast<std::size_t>(__builtin_popcount(hit));
  }
  return m;
}

namespace {
// The (x, y, z, r) of 16 grains as four 16-lane vectors: x[l] = xyzr[4 g_l],
// and so on, for the grains g_0..g_15 of `ids`. One 16-byte load per grain
// and a 4 x 16 transpose: on this host 16 narrow loads and 12 permutes cost
// less than the 4 gathers of 16 floats they replace.
__attribute__((target("avx512f,avx512vl,avx512bw,popcnt"), always_inline)) inline void LoadXyzr16(
    const float* __restrict xyzr, const std::uint32_t* ids, __m512& x, __m512& y, __m512& z,
    __m512& r) {
  const float* g[16];
  for (int l = 0; l < 16; ++l) g[l] = xyzr + 4 * static_cast<std::size_t>(ids[l]);
  __m512 q[4];
  for (int k = 0; k < 4; ++k) {
    q[k] = _mm512_castps128_ps512(_mm_loadu_ps(g[4 * k]));
    q[k] = _mm512_insertf32x4(q[k], _mm_loadu_ps(g[4 * k + 1]), 1);
    q[k] = _mm512_insertf32x4(q[k], _mm_loadu_ps(g[4 * k + 2]), 2);
    q[k] = _mm512_insertf32x4(q[k], _mm_loadu_ps(g[4 * k + 3]), 3);
  }
  const __m512 a = q[0], b = q[1], c = q[2], d = q[3];
  // [x0..x7 | y0..y7] from a|b, [z0..z7 | r0..r7] likewise; then c|d; then
  // the halves joined.
  const __m512i pick_xy = _mm512_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28, 1, 5, 9, 13, 17, 21, 25, 29);
  const __m512i pick_zr = _mm512_setr_epi32(2, 6, 10, 14, 18, 22, 26, 30, 3, 7, 11, 15, 19, 23, 27, 31);
  const __m512 xy_ab = _mm512_permutex2var_ps(a, pick_xy, b), zr_ab = _mm512_permutex2var_ps(a, pick_zr, b);
  const __m512 xy_cd = _mm512_permutex2var_ps(c, pick_xy, d), zr_cd = _mm512_permutex2var_ps(c, pick_zr, d);
  const __m512i lo = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18, 19, 20, 21, 22, 23);
  const __m512i hi = _mm512_setr_epi32(8, 9, 10, 11, 12, 13, 14, 15, 24, 25, 26, 27, 28, 29, 30, 31);
  x = _mm512_permutex2var_ps(xy_ab, lo, xy_cd);
  y = _mm512_permutex2var_ps(xy_ab, hi, xy_cd);
  z = _mm512_permutex2var_ps(zr_ab, lo, zr_cd);
  r = _mm512_permutex2var_ps(zr_ab, hi, zr_cd);
}
}  // namespace


// Pairs [p_begin, p_end) of a block, 16 at a time: writes the slots and
// owners of the candidates (in pair order) at b_pair/b_owner and returns
// their number. A candidate is a pair that may overlap by the single-
// precision test |x_i - x_j|^2 < (r_i + r_j + slack)^2 on the copy xyzr
// (x, y, z, r per grain; the slack bounds its rounding: Rebuild), or that is
// flagged in contact (it may have just opened). Every overlapping pair is a
// candidate; the caller decides each candidate with the exact double-
// precision test. Owner i's data come from the 8 or 16 consecutive grains
// from the first owner on, loaded at once and permuted into the lanes, when
// the 16 pairs' owners span fewer than 16 slots (owners do not decrease
// along the list), from gathers otherwise; xyzr is padded by 16 grains.
__attribute__((target("avx512f,avx512vl,avx512bw,popcnt"))) std::size_t SelectCandidatesAvx512(
    std::uint32_t p_begin, std::uint32_t p_end, const std::uint32_t* __restrict nbr,
    const std::uint32_t* __restrict owner, std::uint32_t owner_end, const float* __restrict xyzr,
    float slack, const std::uint8_t* __restrict contact, std::uint32_t* __restrict b_pair,
    std::uint32_t* __restrict b_owner) {
  const __m512i four = _mm512_set1_epi32(4);
  const __m512i k32 = _mm512_set1_epi32(32);
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512 zero = _mm512_setzero_ps();
  const __m512 widen = _mm512_set1_ps(slack);
  alignas(64) std::uint32_t tail[16];
  std::size_t m = 0;
  for (std::uint32_t p = p_begin; p < p_end; p += 16) {
    const std::uint32_t rem = p_end - p;
    const std::uint32_t count = rem >= 16 ? 16 : rem;
    const __mmask16 live = rem >= 16 ? __mmask16{0xFFFF} : static_cast<__mmask16>((1u << rem) - 1u);
    const __m512i jv = _mm512_maskz_loadu_epi32(live, nbr + p);
    const __m512i i = _mm512_maskz_loadu_epi32(live, owner + p);
    // The last, partial group reads its grains from a copy whose lanes past
    // the end repeat its last pair's second grain (masked off below; a grain
    // this block reads anyway, so no read of a grain that another thread's
    // fused gather may be moving).
    const std::uint32_t* ids = nbr + p;
    if (count < 16) {
      _mm512_store_si512(tail, _mm512_mask_mov_epi32(_mm512_set1_epi32(static_cast<int>(nbr[p + count - 1])),
                                                      live, jv));
      ids = tail;
    }
    __m512 xj, yj, zj, rj;
    LoadXyzr16(xyzr, ids, xj, yj, zj, rj);
    const std::uint32_t i0 = owner[p];
    const std::uint32_t span = owner[p + count - 1] - i0;
    __m512 xi, yi, zi, ri;
    // Lanes past the end hold i = 0: any index they produce is masked off.
    const __m512i t = _mm512_mullo_epi32(_mm512_sub_epi32(i, _mm512_set1_epi32(static_cast<int>(i0))), four);
    const __m512i t1 = _mm512_add_epi32(t, _mm512_set1_epi32(1));
    const __m512i t2 = _mm512_add_epi32(t, _mm512_set1_epi32(2));
    const __m512i t3 = _mm512_add_epi32(t, _mm512_set1_epi32(3));
    const float* src = xyzr + 4 * static_cast<std::size_t>(i0);
    // Near the block's end only the owners' own floats are loaded (4 (span
    // + 1) of them; masked loads touch nothing else): the grains after the
    // block may belong to another thread's blocks, which its fused gather
    // may be moving.
    const std::uint32_t owned = 4 * (span + 1);
    auto first_floats = [](std::uint32_t c) {
      return c >= 16 ? __mmask16{0xFFFF} : static_cast<__mmask16>((1u << c) - 1u);
    };
    const bool inside = i0 + 16 <= owner_end;  // all 16 grains from i0 are the block's
    if (span < 8) {
      // 8 grains (32 floats) hold every owner: float t of them by t's low
      // 5 bits (two-source permutes: GCC 12's one-source form warns).
      const __m512 r0 = inside ? _mm512_loadu_ps(src) : _mm512_maskz_loadu_ps(first_floats(owned), src);
      const __m512 r1 = inside ? _mm512_loadu_ps(src + 16)
                               : _mm512_maskz_loadu_ps(first_floats(owned > 16 ? owned - 16 : 0), src + 16);
      xi = _mm512_permutex2var_ps(r0, t, r1);
      yi = _mm512_permutex2var_ps(r0, t1, r1);
      zi = _mm512_permutex2var_ps(r0, t2, r1);
      ri = _mm512_permutex2var_ps(r0, t3, r1);
    } else if (span < 16) {
      // 16 grains (64 floats): from r0|r1 for t < 32, from r2|r3 otherwise.
      const __m512 r0 = inside ? _mm512_loadu_ps(src) : _mm512_maskz_loadu_ps(first_floats(owned), src);
      const __m512 r1 = inside ? _mm512_loadu_ps(src + 16)
                               : _mm512_maskz_loadu_ps(first_floats(owned - 16), src + 16);
      const __m512 r2 = inside ? _mm512_loadu_ps(src + 32)
                               : _mm512_maskz_loadu_ps(first_floats(owned > 32 ? owned - 32 : 0), src + 32);
      const __m512 r3 = inside ? _mm512_loadu_ps(src + 48)
                               : _mm512_maskz_loadu_ps(first_floats(owned > 48 ? owned - 48 : 0), src + 48);
      xi = _mm512_mask_blend_ps(_mm512_cmpge_epi32_mask(t, k32), _mm512_permutex2var_ps(r0, t, r1),
                                _mm512_permutex2var_ps(r2, t, r3));
      yi = _mm512_mask_blend_ps(_mm512_cmpge_epi32_mask(t1, k32), _mm512_permutex2var_ps(r0, t1, r1),
                                _mm512_permutex2var_ps(r2, t1, r3));
      zi = _mm512_mask_blend_ps(_mm512_cmpge_epi32_mask(t2, k32), _mm512_permutex2var_ps(r0, t2, r1),
                                _mm512_permutex2var_ps(r2, t2, r3));
      ri = _mm512_mask_blend_ps(_mm512_cmpge_epi32_mask(t3, k32), _mm512_permutex2var_ps(r0, t3, r1),
                                _mm512_permutex2var_ps(r2, t3, r3));
    } else {
      const __m512i i4 = _mm512_mullo_epi32(i, four);
      xi = _mm512_mask_i32gather_ps(zero, live, i4, xyzr, 4);
      yi = _mm512_mask_i32gather_ps(zero, live, i4, xyzr + 1, 4);
      zi = _mm512_mask_i32gather_ps(zero, live, i4, xyzr + 2, 4);
      ri = _mm512_mask_i32gather_ps(zero, live, i4, xyzr + 3, 4);
    }
    const __m512 dx = _mm512_sub_ps(xi, xj);
    const __m512 dy = _mm512_sub_ps(yi, yj);
    const __m512 dz = _mm512_sub_ps(zi, zj);
    const __m512 d2 = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(dx, dx), _mm512_mul_ps(dy, dy)),
                                    _mm512_mul_ps(dz, dz));
    const __m512 cut = _mm512_add_ps(_mm512_add_ps(ri, rj), widen);
    const __mmask16 near = _mm512_mask_cmp_ps_mask(live, d2, _mm512_mul_ps(cut, cut), _CMP_LT_OQ);
    const __m128i flags = _mm_maskz_loadu_epi8(live, contact + p);
    const __mmask16 cand = static_cast<__mmask16>(near | _mm_test_epi8_mask(flags, _mm_set1_epi8(1)));
    const __m512i slots = _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(p)), lane);
    _mm512_mask_compressstoreu_epi32(b_pair + m, cand, slots);
    _mm512_mask_compressstoreu_epi32(b_owner + m, cand, i);
    m += static_cast<std::size_t>(__builtin_popcount(cand));
  }
  return m;
}

// IntegrateBlock and the per-grain sums of GatherIntegrate in one pass, with
// AVX-512, 8 grains (24 components, 3 vectors of each array) at a time: each
// component's arithmetic is IntegrateBlock's (the same operations in the
// same order, no FMA), the per-grain terms 0.5·m·((v_x^2 + v_y^2) + v_z^2)
// and m·((g_x x + g_y y) + g_z z) are formed 8 grains at a time from the
// components sorted out by permutes and added to kinetic and grav grain by
// grain in slot order, and |x - ref|^2 goes into max_disp2 by an exact
// running maximum; so the same bits as IntegrateBlock and the scalar sums,
// without their scratch arrays. Also writes the new positions in single
// precision to the first three floats of each grain's four in xyzr (the
// AVX-512 pair pass's copy; the radii stay). The last m % 8 grains run the
// same expressions one at a time.
__attribute__((target("avx512f"))) void IntegrateBlockAvx512(
    std::size_t m, double* __restrict force, double* __restrict vel, double* __restrict pos,
    const float* __restrict ref, const double* __restrict inv_mass, float* __restrict xyzr,
    const Vec3& g, double k1, double k2, double dt, double& kinetic, double& grav,
    double& max_disp2) {
  // Gravity by component along the interleaved x, y, z, x, ... of 8 grains.
  const __m512d g3[3] = {_mm512_setr_pd(g.x, g.y, g.z, g.x, g.y, g.z, g.x, g.y),
                         _mm512_setr_pd(g.z, g.x, g.y, g.z, g.x, g.y, g.z, g.x),
                         _mm512_setr_pd(g.y, g.z, g.x, g.y, g.z, g.x, g.y, g.z)};
  // Grain l's value into its three components' lanes.
  const __m512i expand[3] = {_mm512_setr_epi64(0, 0, 0, 1, 1, 1, 2, 2),
                             _mm512_setr_epi64(2, 3, 3, 3, 4, 4, 4, 5),
                             _mm512_setr_epi64(5, 5, 6, 6, 6, 7, 7, 7)};
  // Component c of the 8 grains from the 24 interleaved values (a | b, then
  // with c): first the lanes from a and b, then the rest from c.
  const __m512i from_ab[3] = {_mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0),
                              _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0),
                              _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0)};
  const __m512i with_c[3] = {_mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13),
                             _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14),
                             _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15)};
  // 12 packed floats (x, y, z of 4 grains) into 4 grains' x, y, z, r lanes.
  const __m512i spread_lo = _mm512_setr_epi32(0, 1, 2, 0, 3, 4, 5, 0, 6, 7, 8, 0, 9, 10, 11, 0);
  const __m512i spread_hi = _mm512_setr_epi32(12, 13, 14, 0, 15, 16, 17, 0, 18, 19, 20, 0, 21, 22, 23, 0);
  const __m512d one = _mm512_set1_pd(1.0), half = _mm512_set1_pd(0.5);
  const __m512d vk1 = _mm512_set1_pd(k1), vk2 = _mm512_set1_pd(k2), vdt = _mm512_set1_pd(dt);
  __m512d running_max = _mm512_set1_pd(max_disp2);
  alignas(64) double ke[8], gr[8];
  std::size_t i = 0;
  for (; i + 8 <= m; i += 8) {
    const std::size_t k0 = 3 * i;
    const __m512d im = _mm512_loadu_pd(inv_mass + i);
    __m512d v2[3], gx[3], d2[3];
    __m256 xf[3];
    for (int c = 0; c < 3; ++c) {
      const std::size_t k = k0 + 8 * static_cast<std::size_t>(c);
      const __m512d imc = _mm512_permutex2var_pd(im, expand[c], im);
      const __m512d f = _mm512_loadu_pd(force + k);
      const __m512d a = _mm512_add_pd(g3[c], _mm512_mul_pd(imc, f));
      const __m512d mass = _mm512_div_pd(one, imc);
      _mm512_storeu_pd(force + k, _mm512_add_pd(f, _mm512_mul_pd(mass, g3[c])));
      const __m512d v_full = _mm512_add_pd(_mm512_loadu_pd(vel + k), _mm512_mul_pd(vk1, a));
      v2[c] = _mm512_mul_pd(v_full, v_full);
      const __m512d x = _mm512_loadu_pd(pos + k);
      gx[c] = _mm512_mul_pd(g3[c], x);
      const __m512d v_half = _mm512_add_pd(v_full, _mm512_mul_pd(vk2, a));
      _mm512_storeu_pd(vel + k, v_half);
      const __m512d x_new = _mm512_add_pd(x, _mm512_mul_pd(vdt, v_half));
      _mm512_storeu_pd(pos + k, x_new);
      xf[c] = _mm512_maskz_cvtpd_ps(0xFF, x_new);  // the maskz forms: GCC 12 warns on the others
      const __m512d d = _mm512_sub_pd(x_new, _mm512_maskz_cvtps_pd(0xFF, _mm256_loadu_ps(ref + k)));
      d2[c] = _mm512_mul_pd(d, d);
    }
    __m512d sv[3], sg[3], sd[3];
    for (int c = 0; c < 3; ++c) {
      sv[c] = _mm512_permutex2var_pd(_mm512_permutex2var_pd(v2[0], from_ab[c], v2[1]), with_c[c], v2[2]);
      sg[c] = _mm512_permutex2var_pd(_mm512_permutex2var_pd(gx[0], from_ab[c], gx[1]), with_c[c], gx[2]);
      sd[c] = _mm512_permutex2var_pd(_mm512_permutex2var_pd(d2[0], from_ab[c], d2[1]), with_c[c], d2[2]);
    }
    const __m512d mass8 = _mm512_div_pd(one, im);
    _mm512_store_pd(ke, _mm512_mul_pd(_mm512_mul_pd(half, mass8), _mm512_add_pd(_mm512_add_pd(sv[0], sv[1]), sv[2])));
    _mm512_store_pd(gr, _mm512_mul_pd(mass8, _mm512_add_pd(_mm512_add_pd(sg[0], sg[1]), sg[2])));
    const __m512d dd = _mm512_add_pd(_mm512_add_pd(sd[0], sd[1]), sd[2]);
    // std::max(acc, dd): dd where acc < dd (a NaN never replaces acc).
    running_max = _mm512_mask_mov_pd(running_max, _mm512_cmp_pd_mask(running_max, dd, _CMP_LT_OQ), dd);
    for (int l = 0; l < 8; ++l) {
      kinetic += ke[l];
      grav -= gr[l];
    }
    const __m512d zero = _mm512_setzero_pd();
    const __m512 xf01 = _mm512_castpd_ps(_mm512_maskz_insertf64x4(
        0xFF, _mm512_maskz_insertf64x4(0xFF, zero, _mm256_castps_pd(xf[0]), 0), _mm256_castps_pd(xf[1]), 1));
    const __m512 xf2 = _mm512_castpd_ps(_mm512_maskz_insertf64x4(0xFF, zero, _mm256_castps_pd(xf[2]), 0));
    _mm512_mask_storeu_ps(xyzr + 4 * i, 0x7777, _mm512_permutex2var_ps(xf01, spread_lo, xf01));
    _mm512_mask_storeu_ps(xyzr + 4 * i + 16, 0x7777, _mm512_permutex2var_ps(xf01, spread_hi, xf2));
  }
  alignas(64) double lanes[8];
  _mm512_store_pd(lanes, running_max);
  for (double v : lanes) max_disp2 = std::max(max_disp2, v);
  for (; i < m; ++i) {
    const double gc[3] = {g.x, g.y, g.z};
    const double mass = 1.0 / inv_mass[i];
    double v2[3], gx[3], d2[3];
    for (int c = 0; c < 3; ++c) {
      const std::size_t k = 3 * i + static_cast<std::size_t>(c);
      const KickDriftTerms t = KickDrift(force[k], vel[k], pos[k], ref[k], gc[c], inv_mass[i], mass, k1, k2, dt);
      v2[c] = t.v2;
      gx[c] = t.gx;
      d2[c] = t.d2;
      xyzr[4 * i + static_cast<std::size_t>(c)] = static_cast<float>(pos[k]);
    }
    AddGrainSums(mass, v2, gx, d2, kinetic, grav, max_disp2);
  }
}

#else  // no AVX-512 kernels in this build: never called (Avx512Available)

bool Avx512Available() { return false; }

std::size_t ScanCellRunAvx512(std::uint32_t, std::uint32_t, bool, const float*, const float*,
                              const float*, const float*, const std::uint32_t*, std::uint32_t, float,
                              float, float, float, std::uint32_t*) {
  std::abort();
}

std::size_t SelectCandidatesAvx512(std::uint32_t, std::uint32_t, const std::uint32_t*,
                                   const std::uint32_t*, std::uint32_t, const float*, float,
                                   const std::uint8_t*, std::uint32_t*, std::uint32_t*) {
  std::abort();
}

void IntegrateBlockAvx512(std::size_t, double*, double*, double*, const float*, const double*, float*,
                          const Vec3&, double, double, double, double&, double&, double&) {
  std::abort();
}

#endif

}  // namespace impactfit::dem
