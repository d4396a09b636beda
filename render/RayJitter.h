#pragma once

#include <cstdint>

namespace fovea {

// Ray-start jitter (DESIGN.md, "Ray-start jitter"). Every ray samples at
// t_k = k dt from its origin, so the rays of neighbouring pixels sample at
// the same distances: on a steep TF the shells of samples cut a surface in
// bands (wood grain). A ray may instead start a fraction j of a step
// earlier, j from an integer hash of its position on the ray grid, so the
// bands become fine noise. The hash is integer arithmetic and j has 24
// bits, exactly representable in float, so C++ and GLSL (raycast.frag's
// rayStartJitter) compute the same j for the same pixel, every kernel
// marches the same samples, and a frame stays deterministic.

// Chris Wellons' lowbias32: a 32-bit integer hash with good avalanche,
// in multiplies and shifts that GLSL's uint computes alike.
constexpr uint32_t jitterHash(uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

// j in [0, 1), in steps of 2^-24, for the pixel at column `x` and row `y`.
constexpr double rayStartJitter(uint32_t x, uint32_t y) {
    return double(jitterHash(x ^ jitterHash(y)) >> 8) * (1.0 / 16777216.0);
}

// Sub-ray k of the n rays of an oversampled pixel at (x, y): the n starts
// spread evenly over the step (j + k' / n, modulo 1), so the pixel's mean
// samples its ray n times as finely as each ray does; k' is k scrambled by
// the pixel's hash (the low bits j leaves unused), so a sub-pixel position
// does not keep one stratum over the whole view. n is 1, 4, 16 or 64:
// every sum is exact in a double.
constexpr double subRayJitter(uint32_t x, uint32_t y, int k, int n) {
    const uint32_t h = jitterHash(x ^ jitterHash(y));
    const uint32_t stratum = (uint32_t(k) ^ h) & uint32_t(n - 1);
    const double v = double(h >> 8) * (1.0 / 16777216.0) + double(stratum) / double(n);
    return v >= 1.0 ? v - 1.0 : v;
}

} // namespace fovea
