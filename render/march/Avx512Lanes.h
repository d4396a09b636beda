#pragma once

// Sixteen lanes on AVX-512 (F, BW, DQ, VL). Include only where that code
// generation is on (render/march/KernelAvx512.cpp), and enter only after
// cpuHasKernel. Indices are 32-bit: packetKernelFits guarantees they reach
// every voxel.
#include "RayMarch.h"
#include "march/Transpose8.h"

#include <cstddef>
#include <cstdint>
#include <immintrin.h>

// Lane operations are a handful of instructions each: always inlined, so
// that none becomes a call (GCC's unit-growth limits left some out of line).
#ifndef FOVEA_LANE
#define FOVEA_LANE inline __attribute__((always_inline))
#define FOVEA_LANE_STATIC static inline __attribute__((always_inline))
#endif

namespace fovea::lanes_avx512 {

struct F {
    __m512 v;
};
struct I {
    __m512i v;
};
struct M {
    __mmask16 v;
};

struct Lanes {
    static constexpr int N = 16;
    static constexpr std::size_t Width = N; // for array bounds
    using Int = int32_t;
    using F = lanes_avx512::F;
    using I = lanes_avx512::I;
    using M = lanes_avx512::M;
    FOVEA_LANE_STATIC F f(float v) { return {_mm512_set1_ps(v)}; }
    FOVEA_LANE_STATIC I i(int64_t v) { return {_mm512_set1_epi32(int32_t(v))}; }
    FOVEA_LANE_STATIC M none() { return {__mmask16(0)}; }
    FOVEA_LANE_STATIC M all() { return {__mmask16(0xffff)}; }
    FOVEA_LANE_STATIC M fromBits(unsigned bits) { return {__mmask16(bits & 0xffffu)}; }
    FOVEA_LANE_STATIC F loadF(const float* p) { return {_mm512_loadu_ps(p)}; }
    FOVEA_LANE_STATIC I loadI(const Int* p) { return {_mm512_loadu_si512(p)}; }
    FOVEA_LANE_STATIC void storeF(float* p, F a) { _mm512_storeu_ps(p, a.v); }
    FOVEA_LANE_STATIC void storeI(Int* p, I a) { _mm512_storeu_si512(p, a.v); }
};

FOVEA_LANE F operator+(F a, F b) {
    return {_mm512_add_ps(a.v, b.v)};
}
FOVEA_LANE F operator-(F a, F b) {
    return {_mm512_sub_ps(a.v, b.v)};
}
FOVEA_LANE F operator*(F a, F b) {
    return {_mm512_mul_ps(a.v, b.v)};
}
FOVEA_LANE F operator/(F a, F b) {
    return {_mm512_div_ps(a.v, b.v)};
}
FOVEA_LANE F min(F a, F b) {
    return {_mm512_min_ps(a.v, b.v)};
}
FOVEA_LANE F max(F a, F b) {
    return {_mm512_max_ps(a.v, b.v)};
}
FOVEA_LANE F sqrt(F a) {
    return {_mm512_sqrt_ps(a.v)};
}
FOVEA_LANE F floor(F a) {
    return {_mm512_roundscale_ps(a.v, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC)};
}
FOVEA_LANE F abs(F a) {
    return {_mm512_abs_ps(a.v)};
}
FOVEA_LANE F toF(I a) {
    return {_mm512_cvtepi32_ps(a.v)};
}
FOVEA_LANE I truncate(F a) {
    return {_mm512_cvttps_epi32(a.v)};
}
FOVEA_LANE M gt(F a, F b) {
    return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_GT_OQ)};
}
FOVEA_LANE M ge(F a, F b) {
    return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_GE_OQ)};
}
FOVEA_LANE M eq(F a, F b) {
    return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_EQ_OQ)};
}
FOVEA_LANE F select(M m, F yes, F no) {
    return {_mm512_mask_blend_ps(m.v, no.v, yes.v)};
}
FOVEA_LANE F keep(M m, F a) {
    return {_mm512_maskz_mov_ps(m.v, a.v)};
}

FOVEA_LANE I operator+(I a, I b) {
    return {_mm512_add_epi32(a.v, b.v)};
}
FOVEA_LANE I operator-(I a, I b) {
    return {_mm512_sub_epi32(a.v, b.v)};
}
FOVEA_LANE I operator*(I a, I b) {
    return {_mm512_mullo_epi32(a.v, b.v)};
}
FOVEA_LANE I operator&(I a, I b) {
    return {_mm512_and_si512(a.v, b.v)};
}
FOVEA_LANE I shiftRight(I a, int n) {
    return {_mm512_srai_epi32(a.v, unsigned(n))};
}
FOVEA_LANE I shiftLeft(I a, int n) {
    return {_mm512_slli_epi32(a.v, unsigned(n))};
}
FOVEA_LANE I min(I a, I b) {
    return {_mm512_min_epi32(a.v, b.v)};
}
FOVEA_LANE I max(I a, I b) {
    return {_mm512_max_epi32(a.v, b.v)};
}
FOVEA_LANE M gt(I a, I b) {
    return {_mm512_cmpgt_epi32_mask(a.v, b.v)};
}
FOVEA_LANE M eq(I a, I b) {
    return {_mm512_cmpeq_epi32_mask(a.v, b.v)};
}
FOVEA_LANE I select(M m, I yes, I no) {
    return {_mm512_mask_blend_epi32(m.v, no.v, yes.v)};
}
FOVEA_LANE I low16(I pair) {
    return {_mm512_srai_epi32(_mm512_slli_epi32(pair.v, 16), 16)};
}
FOVEA_LANE I high16(I pair) {
    return {_mm512_srai_epi32(pair.v, 16)};
}

FOVEA_LANE M operator&(M a, M b) {
    return {__mmask16(a.v & b.v)};
}
FOVEA_LANE M operator|(M a, M b) {
    return {__mmask16(a.v | b.v)};
}
FOVEA_LANE M andNot(M a, M b) {
    return {__mmask16(~a.v & b.v)};
} // b without a
FOVEA_LANE bool any(M m) {
    return m.v != 0;
}
FOVEA_LANE bool none(M m) {
    return m.v == 0;
}
FOVEA_LANE unsigned bits(M m) {
    return unsigned(m.v);
}
FOVEA_LANE int count(M m) {
    return __builtin_popcount(unsigned(m.v));
}

// Each 32-bit gather brings a voxel and its +x neighbour (sx is 1).
FOVEA_LANE I gatherPairsInto(I into, const int16_t* voxels, I index, M m, int64_t /*sx*/) {
    return {_mm512_mask_i32gather_epi32(into.v, m.v, index.v, voxels, 2)};
}
// Two 64-bit gathers of eight lanes bring v(x - 1) .. v(x + 2) of each row.
FOVEA_LANE void gatherWide(const int16_t* voxels, I index, M wide, int64_t /*sx*/, I& pair,
                           I& below, I& above) {
    const __m512i at = _mm512_sub_epi32(index.v, _mm512_set1_epi32(1));
    const __m512i lo = _mm512_mask_i32gather_epi64(_mm512_setzero_si512(), __mmask8(wide.v & 0xff),
                                                   _mm512_castsi512_si256(at), voxels, 2);
    const __m512i hi = _mm512_mask_i32gather_epi64(_mm512_setzero_si512(), __mmask8(wide.v >> 8),
                                                   _mm512_extracti64x4_epi64(at, 1), voxels, 2);
    // Lane l's quad v(x - 1) | v(x) << 16 | v(x + 1) << 32 | v(x + 2) << 48:
    // the even dwords hold the first two voxels, the odd ones the last two.
    const __m512i evens =
        _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
    const __m512i odds =
        _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
    const __m512i even = _mm512_permutex2var_epi32(lo, evens, hi); // v(x - 1) | v(x) << 16
    const __m512i odd = _mm512_permutex2var_epi32(lo, odds, hi);   // v(x + 1) | v(x + 2) << 16
    pair = {_mm512_or_si512(_mm512_srli_epi32(even, 16), _mm512_slli_epi32(odd, 16))};
    below = low16(I{even});
    above = high16(I{odd});
}
// The byte tables (distance map, refine flags) are padded: 4-byte reads of their last entry stay
// inside.
FOVEA_LANE I gatherBytes(const uint8_t* base, I index, M m) {
    return {
        _mm512_and_si512(_mm512_mask_i32gather_epi32(_mm512_setzero_si512(), m.v, index.v, base, 1),
                         _mm512_set1_epi32(0xff))};
}
FOVEA_LANE I gatherInts(const int32_t* base, I index, M m) {
    return {_mm512_mask_i32gather_epi32(_mm512_setzero_si512(), m.v, index.v, base, 4)};
}
FOVEA_LANE F gatherFloats(const float* base, I index) {
    return {_mm512_i32gather_ps(index.v, base, 4)};
}

// Sixteen rows of eight floats (row l at rows[l]) into eight registers of
// sixteen lanes: two 8x8 transposes, the halves joined. Loads and shuffles
// are cheaper than sixteen-lane gathers, which measured 4-6 % slower on
// steep pre-integrated.
FOVEA_LANE void transposeRows(const float* const rows[16], F out[8]) {
    __m256 lo[8], hi[8];
    for (int l = 0; l < 8; ++l) {
        lo[l] = _mm256_loadu_ps(rows[l]);
        hi[l] = _mm256_loadu_ps(rows[l + 8]);
    }
    march::transpose8(lo);
    march::transpose8(hi);
    for (int ch = 0; ch < 8; ++ch)
        out[ch] = {_mm512_insertf32x8(_mm512_castps256_ps512(lo[ch]), hi[ch], 1)};
}
// The eight floats of each lane's table row.
FOVEA_LANE void tableRows(const ClassifiedPair* table, I row, F out[8]) {
    alignas(64) int32_t at[16];
    _mm512_store_si512(at, row.v);
    const float* rows[16];
    for (int l = 0; l < 16; ++l)
        rows[l] = &table[at[l]].a0;
    transposeRows(rows, out);
}
// Entries `row` and row + 1 (side by side: 8 floats), and the same one row on.
FOVEA_LANE void segmentRows(const ClassifiedSample* segments, I row, int64_t rowStride, F front[8], F back[8]) {
    alignas(64) int32_t at[16];
    _mm512_store_si512(at, row.v);
    const float* f[16];
    const float* b[16];
    for (int l = 0; l < 16; ++l) {
        f[l] = &segments[at[l]].opacity;
        b[l] = &segments[at[l] + rowStride].opacity;
    }
    transposeRows(f, front);
    transposeRows(b, back);
}

} // namespace fovea::lanes_avx512
