#pragma once

// One lane: the march's operations on plain floats and 64-bit integers, with
// x86's semantics where C++'s differ (min and max return the second operand
// on ties and NaN, as minps and maxps do), so that this instantiation is the
// wide ones lane by lane, bit for bit. It is the march's readable form and
// serves every ray the wide kernels cannot address (64-bit indices).
#include "RayMarch.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

// Lane operations are a handful of instructions each: always inlined, so
// that none becomes a call (GCC's unit-growth limits left some out of line).
#ifndef FOVEA_LANE
#define FOVEA_LANE inline __attribute__((always_inline))
#define FOVEA_LANE_STATIC static inline __attribute__((always_inline))
#endif

namespace fovea::lanes_scalar {

struct F {
    float v;
};
struct I {
    int64_t v;
};
struct M {
    bool v;
};

struct Lanes {
    static constexpr int N = 1;
    static constexpr std::size_t Width = N; // for array bounds
    using Int = int64_t;
    using F = lanes_scalar::F;
    using I = lanes_scalar::I;
    using M = lanes_scalar::M;
    FOVEA_LANE_STATIC F f(float v) { return {v}; }
    FOVEA_LANE_STATIC I i(int64_t v) { return {v}; }
    FOVEA_LANE_STATIC M none() { return {false}; }
    FOVEA_LANE_STATIC M all() { return {true}; }
    FOVEA_LANE_STATIC M fromBits(unsigned bits) { return {(bits & 1u) != 0}; }
    FOVEA_LANE_STATIC F loadF(const float* p) { return {p[0]}; }
    FOVEA_LANE_STATIC I loadI(const Int* p) { return {p[0]}; }
    FOVEA_LANE_STATIC void storeF(float* p, F a) { p[0] = a.v; }
    FOVEA_LANE_STATIC void storeI(Int* p, I a) { p[0] = a.v; }
};

FOVEA_LANE F operator+(F a, F b) {
    return {a.v + b.v};
}
FOVEA_LANE F operator-(F a, F b) {
    return {a.v - b.v};
}
FOVEA_LANE F operator*(F a, F b) {
    return {a.v * b.v};
}
FOVEA_LANE F operator/(F a, F b) {
    return {a.v / b.v};
}
FOVEA_LANE F min(F a, F b) {
    return {a.v < b.v ? a.v : b.v};
}
FOVEA_LANE F max(F a, F b) {
    return {a.v > b.v ? a.v : b.v};
}
FOVEA_LANE F sqrt(F a) {
    return {std::sqrt(a.v)};
}
FOVEA_LANE F floor(F a) {
    return {std::floor(a.v)};
}
FOVEA_LANE F abs(F a) {
    return {std::fabs(a.v)};
}
FOVEA_LANE F toF(I a) {
    return {float(a.v)};
}
// cvttps' truncation: out of the 32-bit range (or NaN), INT32_MIN.
FOVEA_LANE I truncate(F a) {
    return {a.v > -2147483648.0f && a.v < 2147483648.0f ? int64_t(a.v) : int64_t(INT32_MIN)};
}
FOVEA_LANE M gt(F a, F b) {
    return {a.v > b.v};
}
FOVEA_LANE M ge(F a, F b) {
    return {a.v >= b.v};
}
FOVEA_LANE M eq(F a, F b) {
    return {a.v == b.v};
}
FOVEA_LANE F select(M m, F yes, F no) {
    return m.v ? yes : no;
}
FOVEA_LANE F keep(M m, F a) {
    return m.v ? a : F{0.0f};
}

FOVEA_LANE I operator+(I a, I b) {
    return {a.v + b.v};
}
FOVEA_LANE I operator-(I a, I b) {
    return {a.v - b.v};
}
FOVEA_LANE I operator*(I a, I b) {
    return {a.v * b.v};
}
FOVEA_LANE I operator&(I a, I b) {
    return {a.v & b.v};
}
FOVEA_LANE I shiftRight(I a, int n) {
    return {a.v >> n};
}
FOVEA_LANE I shiftLeft(I a, int n) {
    return {int64_t(uint64_t(a.v) << n)};
}
FOVEA_LANE I min(I a, I b) {
    return {a.v < b.v ? a.v : b.v};
}
FOVEA_LANE I max(I a, I b) {
    return {a.v > b.v ? a.v : b.v};
}
FOVEA_LANE M gt(I a, I b) {
    return {a.v > b.v};
}
FOVEA_LANE M eq(I a, I b) {
    return {a.v == b.v};
}
FOVEA_LANE I select(M m, I yes, I no) {
    return m.v ? yes : no;
}
// The low and high 16 bits of a voxel pair, sign-extended.
FOVEA_LANE I low16(I pair) {
    return {int64_t(int16_t(uint16_t(uint64_t(pair.v) & 0xffffu)))};
}
FOVEA_LANE I high16(I pair) {
    return {int64_t(int16_t(uint16_t((uint64_t(pair.v) >> 16) & 0xffffu)))};
}

FOVEA_LANE M operator&(M a, M b) {
    return {a.v && b.v};
}
FOVEA_LANE M operator|(M a, M b) {
    return {a.v || b.v};
}
FOVEA_LANE M andNot(M a, M b) {
    return {!a.v && b.v};
} // b without a
FOVEA_LANE bool any(M m) {
    return m.v;
}
FOVEA_LANE bool none(M m) {
    return !m.v;
}
FOVEA_LANE int count(M m) {
    return m.v ? 1 : 0;
}
FOVEA_LANE unsigned bits(M m) {
    return m.v ? 1u : 0u;
}

// v[index] | v[index + sx] << 16 for the lanes of m (others keep `into`).
FOVEA_LANE I gatherPairsInto(I into, const int16_t* voxels, I index, M m, int64_t sx) {
    if (!m.v)
        return into;
    const uint32_t lo = uint16_t(voxels[index.v]), hi = uint16_t(voxels[index.v + sx]);
    return {int64_t(int32_t(lo | hi << 16))};
}
// Each lane's row four voxels wide: v(x - 1) .. v(x + 2) for the lanes of
// `wide` (x inside along its axis): the pair, and the voxels below and above it.
FOVEA_LANE void gatherWide(const int16_t* voxels, I index, M wide, int64_t sx, I& pair, I& below,
                           I& above) {
    pair = below = above = {0};
    if (!wide.v)
        return;
    pair = gatherPairsInto(pair, voxels, index, wide, sx);
    below = {voxels[index.v - sx]};
    above = {voxels[index.v + 2 * sx]};
}
FOVEA_LANE I gatherBytes(const uint8_t* base, I index, M m) {
    return {m.v ? int64_t(base[index.v]) : 0};
}
FOVEA_LANE I gatherInts(const int32_t* base, I index, M m) {
    return {m.v ? int64_t(base[index.v]) : 0};
}
FOVEA_LANE F gatherFloats(const float* base, I index) {
    return {base[index.v]};
}
// The eight floats of each lane's table row (a ClassifiedPair): out[ch].
FOVEA_LANE void tableRows(const ClassifiedPair* table, I row, F out[8]) {
    const ClassifiedPair& e = table[row.v];
    const float v[8] = {e.a0, e.a1, e.r0, e.r1, e.g0, e.g1, e.b0, e.b1};
    for (int ch = 0; ch < 8; ++ch)
        out[ch] = {v[ch]};
}
// Entries `row` and row + 1 of the segment table (8 floats: the channels of
// the first, then of the second), and the same one row on.
FOVEA_LANE void segmentRows(const ClassifiedSample* segments, I row, int64_t rowStride, F front[8],
                            F back[8]) {
    const ClassifiedSample* f = segments + row.v;
    const ClassifiedSample* b = f + rowStride;
    const float fv[8] = {f[0].opacity, f[0].r, f[0].g, f[0].b,
                         f[1].opacity, f[1].r, f[1].g, f[1].b};
    const float bv[8] = {b[0].opacity, b[0].r, b[0].g, b[0].b,
                         b[1].opacity, b[1].r, b[1].g, b[1].b};
    for (int ch = 0; ch < 8; ++ch) {
        front[ch] = {fv[ch]};
        back[ch] = {bv[ch]};
    }
}

} // namespace fovea::lanes_scalar
