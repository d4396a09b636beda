#pragma once

// Eight lanes on AVX2. Include only where AVX2 code generation is on
// (render/march/KernelAvx2.cpp), and enter only after cpuHasKernel.
// Indices are 32-bit: packetKernelFits guarantees they reach every voxel.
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

namespace fovea::lanes_avx2 {

struct F {
    __m256 v;
};
struct I {
    __m256i v;
};
struct M {
    __m256i v; // all ones in a lane that is in
};

struct Lanes {
    static constexpr int N = 8;
    static constexpr std::size_t Width = N; // for array bounds
    using Int = int32_t;
    using F = lanes_avx2::F;
    using I = lanes_avx2::I;
    using M = lanes_avx2::M;
    FOVEA_LANE_STATIC F f(float v) { return {_mm256_set1_ps(v)}; }
    FOVEA_LANE_STATIC I i(int64_t v) { return {_mm256_set1_epi32(int32_t(v))}; }
    FOVEA_LANE_STATIC M none() { return {_mm256_setzero_si256()}; }
    FOVEA_LANE_STATIC M all() { return {_mm256_set1_epi32(-1)}; }
    FOVEA_LANE_STATIC M fromBits(unsigned bits) {
        const __m256i lane = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
        return {_mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(int32_t(bits)), lane), lane)};
    }
    FOVEA_LANE_STATIC F loadF(const float* p) { return {_mm256_loadu_ps(p)}; }
    FOVEA_LANE_STATIC I loadI(const Int* p) {
        return {_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p))};
    }
    FOVEA_LANE_STATIC void storeF(float* p, F a) { _mm256_storeu_ps(p, a.v); }
    FOVEA_LANE_STATIC void storeI(Int* p, I a) {
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), a.v);
    }
};

FOVEA_LANE __m256 ps(M m) {
    return _mm256_castsi256_ps(m.v);
}

FOVEA_LANE F operator+(F a, F b) {
    return {_mm256_add_ps(a.v, b.v)};
}
FOVEA_LANE F operator-(F a, F b) {
    return {_mm256_sub_ps(a.v, b.v)};
}
FOVEA_LANE F operator*(F a, F b) {
    return {_mm256_mul_ps(a.v, b.v)};
}
FOVEA_LANE F operator/(F a, F b) {
    return {_mm256_div_ps(a.v, b.v)};
}
FOVEA_LANE F min(F a, F b) {
    return {_mm256_min_ps(a.v, b.v)};
}
FOVEA_LANE F max(F a, F b) {
    return {_mm256_max_ps(a.v, b.v)};
}
FOVEA_LANE F sqrt(F a) {
    return {_mm256_sqrt_ps(a.v)};
}
FOVEA_LANE F floor(F a) {
    return {_mm256_floor_ps(a.v)};
}
FOVEA_LANE F abs(F a) {
    return {_mm256_andnot_ps(_mm256_set1_ps(-0.0f), a.v)};
}
FOVEA_LANE F toF(I a) {
    return {_mm256_cvtepi32_ps(a.v)};
}
FOVEA_LANE I truncate(F a) {
    return {_mm256_cvttps_epi32(a.v)};
}
FOVEA_LANE M gt(F a, F b) {
    return {_mm256_castps_si256(_mm256_cmp_ps(a.v, b.v, _CMP_GT_OQ))};
}
FOVEA_LANE M ge(F a, F b) {
    return {_mm256_castps_si256(_mm256_cmp_ps(a.v, b.v, _CMP_GE_OQ))};
}
FOVEA_LANE M eq(F a, F b) {
    return {_mm256_castps_si256(_mm256_cmp_ps(a.v, b.v, _CMP_EQ_OQ))};
}
FOVEA_LANE F select(M m, F yes, F no) {
    return {_mm256_blendv_ps(no.v, yes.v, ps(m))};
}
FOVEA_LANE F keep(M m, F a) {
    return {_mm256_and_ps(a.v, ps(m))};
}

FOVEA_LANE I operator+(I a, I b) {
    return {_mm256_add_epi32(a.v, b.v)};
}
FOVEA_LANE I operator-(I a, I b) {
    return {_mm256_sub_epi32(a.v, b.v)};
}
FOVEA_LANE I operator*(I a, I b) {
    return {_mm256_mullo_epi32(a.v, b.v)};
}
FOVEA_LANE I operator&(I a, I b) {
    return {_mm256_and_si256(a.v, b.v)};
}
FOVEA_LANE I shiftRight(I a, int n) {
    return {_mm256_srai_epi32(a.v, n)};
}
FOVEA_LANE I shiftLeft(I a, int n) {
    return {_mm256_slli_epi32(a.v, n)};
}
FOVEA_LANE I min(I a, I b) {
    return {_mm256_min_epi32(a.v, b.v)};
}
FOVEA_LANE I max(I a, I b) {
    return {_mm256_max_epi32(a.v, b.v)};
}
FOVEA_LANE M gt(I a, I b) {
    return {_mm256_cmpgt_epi32(a.v, b.v)};
}
FOVEA_LANE M eq(I a, I b) {
    return {_mm256_cmpeq_epi32(a.v, b.v)};
}
FOVEA_LANE I select(M m, I yes, I no) {
    return {_mm256_blendv_epi8(no.v, yes.v, m.v)};
}
FOVEA_LANE I low16(I pair) {
    return {_mm256_srai_epi32(_mm256_slli_epi32(pair.v, 16), 16)};
}
FOVEA_LANE I high16(I pair) {
    return {_mm256_srai_epi32(pair.v, 16)};
}

FOVEA_LANE M operator&(M a, M b) {
    return {_mm256_and_si256(a.v, b.v)};
}
FOVEA_LANE M operator|(M a, M b) {
    return {_mm256_or_si256(a.v, b.v)};
}
FOVEA_LANE M andNot(M a, M b) {
    return {_mm256_andnot_si256(a.v, b.v)};
} // b without a
FOVEA_LANE bool any(M m) {
    return !_mm256_testz_si256(m.v, m.v);
}
FOVEA_LANE bool none(M m) {
    return _mm256_testz_si256(m.v, m.v);
}
FOVEA_LANE unsigned bits(M m) {
    return unsigned(_mm256_movemask_ps(ps(m)));
}
FOVEA_LANE int count(M m) {
    return __builtin_popcount(bits(m));
}

// Each 32-bit gather brings a voxel and its +x neighbour (sx is 1).
FOVEA_LANE I gatherPairsInto(I into, const int16_t* voxels, I index, M m, int64_t /*sx*/) {
    return {
        _mm256_mask_i32gather_epi32(into.v, reinterpret_cast<const int*>(voxels), index.v, m.v, 2)};
}
// Two 64-bit gathers of four lanes bring v(x - 1) .. v(x + 2) of each row.
FOVEA_LANE void gatherWide(const int16_t* voxels, I index, M wide, int64_t /*sx*/, I& pair,
                           I& below, I& above) {
    const __m256i maskLo = _mm256_cvtepi32_epi64(_mm256_castsi256_si128(wide.v));
    const __m256i maskHi = _mm256_cvtepi32_epi64(_mm256_extracti128_si256(wide.v, 1));
    const __m256i split = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7); // even dwords low, odd high
    const auto* quads = reinterpret_cast<const long long*>(voxels);
    const __m256i at = _mm256_sub_epi32(index.v, _mm256_set1_epi32(1));
    const __m256i lo = _mm256_permutevar8x32_epi32(
        _mm256_mask_i32gather_epi64(_mm256_setzero_si256(), quads, _mm256_castsi256_si128(at),
                                    maskLo, 2),
        split);
    const __m256i hi = _mm256_permutevar8x32_epi32(
        _mm256_mask_i32gather_epi64(_mm256_setzero_si256(), quads, _mm256_extracti128_si256(at, 1),
                                    maskHi, 2),
        split);
    const __m256i even = _mm256_permute2x128_si256(lo, hi, 0x20); // v(x - 1) | v(x) << 16
    const __m256i odd = _mm256_permute2x128_si256(lo, hi, 0x31);  // v(x + 1) | v(x + 2) << 16
    pair = {_mm256_or_si256(_mm256_srli_epi32(even, 16), _mm256_slli_epi32(odd, 16))};
    below = low16(I{even});
    above = high16(I{odd});
}
// The byte tables (distance map, refine flags) are padded: 4-byte reads of their last entry stay
// inside.
FOVEA_LANE I gatherBytes(const uint8_t* base, I index, M m) {
    return {_mm256_and_si256(_mm256_mask_i32gather_epi32(_mm256_setzero_si256(),
                                                         reinterpret_cast<const int*>(base),
                                                         index.v, m.v, 1),
                             _mm256_set1_epi32(0xff))};
}
FOVEA_LANE I gatherInts(const int32_t* base, I index, M m) {
    return {_mm256_mask_i32gather_epi32(_mm256_setzero_si256(), reinterpret_cast<const int*>(base),
                                        index.v, m.v, 4)};
}
FOVEA_LANE F gatherFloats(const float* base, I index) {
    return {_mm256_i32gather_ps(base, index.v, 4)};
}

// One 32-byte row per lane, transposed into one register per channel end.
FOVEA_LANE void tableRows(const ClassifiedPair* table, I row, F out[8]) {
    alignas(32) int32_t rows[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(rows), row.v);
    __m256 r[8];
    for (int l = 0; l < 8; ++l)
        r[l] = _mm256_load_ps(&table[rows[l]].a0);
    march::transpose8(r);
    for (int ch = 0; ch < 8; ++ch)
        out[ch] = {r[ch]};
}
// Entries j and j + 1 lie side by side: one unaligned 32-byte load per lane and row, transposed.
FOVEA_LANE void segmentRows(const ClassifiedSample* segments, I row, int64_t rowStride, F front[8],
                            F back[8]) {
    alignas(32) int32_t rows[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(rows), row.v);
    __m256 f[8], b[8];
    for (int l = 0; l < 8; ++l) {
        f[l] = _mm256_loadu_ps(&segments[rows[l]].opacity);
        b[l] = _mm256_loadu_ps(&segments[rows[l] + rowStride].opacity);
    }
    march::transpose8(f);
    march::transpose8(b);
    for (int ch = 0; ch < 8; ++ch) {
        front[ch] = {f[ch]};
        back[ch] = {b[ch]};
    }
}

} // namespace fovea::lanes_avx2
