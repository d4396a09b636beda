// The 8-ray packet kernel: the scalar kernel's float operations, lane by lane,
// on AVX2. Compiled for AVX2 only in this function (no -march flags, no FMA),
// chosen at run time when the processor has it.
#include "RayMarch.h"

#include "Camera.h"
#include "MinMaxBlocks.h"

#include <immintrin.h>

#include <algorithm>
#include <climits>

namespace fovea {

bool packetKernelFits(const MarchContext& c) {
    // 32-bit gather offsets and cell indices, and an x neighbour next to every voxel read.
    const int64_t cells = std::max({c.n[0], c.n[1], c.n[2]});
    return c.stride[0] == 1 && c.stride[1] > 0 && c.stride[2] > 0 &&
           c.windowVoxels < (int64_t(1) << 31) - 1 && cells < (int64_t(1) << 30) && c.tableLast < (1 << 27) &&
           8 * c.blockCount < (int64_t(1) << 31);
}

// GCC takes a target for the rest of the file; clang (the fuzz preset) an
// attribute on every function in it. Both leave the rest of the program
// free of AVX2, which is only entered after the CPU check.
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif

namespace {

// Ray parameter where each lane leaves, along one axis, the clear cube of
// `dist` blocks that starts at its block and extends along its octant, shrunk
// by a margin; +inf when the ray does not move along the axis.
__m256 emptyBoxExit(__m256i cell, __m256i dist, __m256 o, __m256 d, __m256 inv) {
    const __m256 margin = _mm256_set1_ps(0.01f);
    const __m256i block = _mm256_srai_epi32(cell, MinMaxBlocks::BlockShift);
    const __m256 lo = _mm256_add_ps(
        _mm256_cvtepi32_ps(_mm256_slli_epi32(
            _mm256_add_epi32(_mm256_sub_epi32(block, dist), _mm256_set1_epi32(1)), MinMaxBlocks::BlockShift)),
        margin);
    const __m256 hi = _mm256_sub_ps(
        _mm256_cvtepi32_ps(_mm256_slli_epi32(_mm256_add_epi32(block, dist), MinMaxBlocks::BlockShift)), margin);
    const __m256 zero = _mm256_setzero_ps();
    const __m256 bound = _mm256_blendv_ps(lo, hi, _mm256_cmp_ps(d, zero, _CMP_GT_OQ));
    const __m256 t = _mm256_mul_ps(_mm256_sub_ps(bound, o), inv);
    return _mm256_blendv_ps(t, _mm256_set1_ps(__builtin_inff()), _mm256_cmp_ps(d, zero, _CMP_EQ_OQ));
}

// 8x8 float transpose: row l of the input becomes lane l of every output.
void transpose8(__m256& r0, __m256& r1, __m256& r2, __m256& r3, __m256& r4, __m256& r5, __m256& r6,
                __m256& r7) {
    const __m256 u0 = _mm256_unpacklo_ps(r0, r1), u1 = _mm256_unpackhi_ps(r0, r1);
    const __m256 u2 = _mm256_unpacklo_ps(r2, r3), u3 = _mm256_unpackhi_ps(r2, r3);
    const __m256 u4 = _mm256_unpacklo_ps(r4, r5), u5 = _mm256_unpackhi_ps(r4, r5);
    const __m256 u6 = _mm256_unpacklo_ps(r6, r7), u7 = _mm256_unpackhi_ps(r6, r7);
    const __m256 s0 = _mm256_shuffle_ps(u0, u2, 0x44), s1 = _mm256_shuffle_ps(u0, u2, 0xEE);
    const __m256 s2 = _mm256_shuffle_ps(u1, u3, 0x44), s3 = _mm256_shuffle_ps(u1, u3, 0xEE);
    const __m256 s4 = _mm256_shuffle_ps(u4, u6, 0x44), s5 = _mm256_shuffle_ps(u4, u6, 0xEE);
    const __m256 s6 = _mm256_shuffle_ps(u5, u7, 0x44), s7 = _mm256_shuffle_ps(u5, u7, 0xEE);
    r0 = _mm256_permute2f128_ps(s0, s4, 0x20);
    r1 = _mm256_permute2f128_ps(s1, s5, 0x20);
    r2 = _mm256_permute2f128_ps(s2, s6, 0x20);
    r3 = _mm256_permute2f128_ps(s3, s7, 0x20);
    r4 = _mm256_permute2f128_ps(s0, s4, 0x31);
    r5 = _mm256_permute2f128_ps(s1, s5, 0x31);
    r6 = _mm256_permute2f128_ps(s2, s6, 0x31);
    r7 = _mm256_permute2f128_ps(s3, s7, 0x31);
}

__m256 lerp(__m256 a, __m256 b, __m256 t) { return _mm256_add_ps(a, _mm256_mul_ps(t, _mm256_sub_ps(b, a))); }
__m256i low16(__m256i pair) { return _mm256_srai_epi32(_mm256_slli_epi32(pair, 16), 16); }
__m256i high16(__m256i pair) { return _mm256_srai_epi32(pair, 16); }

// The voxel pairs of the sample's cell, as marchPacket8 gathered them: rows
// (y, z), (y + 1, z), (y, z + 1), (y + 1, z + 1), each holding x and x + 1.
struct CellRows {
    __m256i base; // voxel index of the cell's first corner
    __m256i rows[4];
    // Read for a gradient (Packet::wideRows), each row comes four voxels
    // wide: below and above hold v(x - 1) and v(x + 2) of each row, the x
    // differences' neighbours, for the lanes with a voxel on either side
    // along x.
    __m256i below[4], above[4];
};

// shadeSample's terms, eight at once: the same float operations in the same
// order, so the bytes equal the scalar kernel's.
struct PackedShade {
    __m256 diffuse, specular, opacity;
};

// shadingGradient's cell components (RayMarch.cpp's cellComponent), in
// stored units per index step: component a for the lanes of along[a]. The
// cell's rows were read for a gradient (Packet::value), so every lane of
// along[0] has its x neighbours in them.
void cellComponents(const MarchContext& c, const __m256i along[3], const CellRows& cell, __m256 fx, __m256 fy,
                    __m256 fz, __m256 g[3]) {
    const int* voxels = reinterpret_cast<const int*>(c.voxels);
    const int sy = int(c.stride[1]), sz = int(c.stride[2]);
    auto gather = [&](int offset, __m256i lanes) {
        return _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), voxels,
                                           _mm256_add_epi32(cell.base, _mm256_set1_epi32(offset)), lanes, 2);
    };
    auto any = [](__m256i lanes) { return !_mm256_testz_si256(lanes, lanes); };
    const __m256 half = _mm256_set1_ps(0.5f);
    auto difference = [&](__m256i hi, __m256i lo) { return _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_sub_epi32(hi, lo)), half); };
    __m256 q[3][8]; // per component, corners k = dx + 2 dy + 4 dz
    for (int r = 0; r < 4; ++r) { // x: v(x + 1) - v(x - 1) and v(x + 2) - v(x)
        q[0][2 * r] = difference(high16(cell.rows[r]), cell.below[r]);
        q[0][2 * r + 1] = difference(cell.above[r], low16(cell.rows[r]));
    }
    const bool alongY = any(along[1]), alongZ = any(along[2]);
    for (int dz = 0; dz < 2 && alongY; ++dz) { // y: rows y - 1 and y + 2
        const __m256i below = gather(dz * sz - sy, along[1]), above = gather(dz * sz + 2 * sy, along[1]);
        const __m256i& y0 = cell.rows[2 * dz];
        const __m256i& y1 = cell.rows[2 * dz + 1];
        q[1][4 * dz] = difference(low16(y1), low16(below));
        q[1][4 * dz + 1] = difference(high16(y1), high16(below));
        q[1][4 * dz + 2] = difference(low16(above), low16(y0));
        q[1][4 * dz + 3] = difference(high16(above), high16(y0));
    }
    for (int dy = 0; dy < 2 && alongZ; ++dy) { // z: rows z - 1 and z + 2
        const __m256i below = gather(dy * sy - sz, along[2]), above = gather(dy * sy + 2 * sz, along[2]);
        const __m256i& z0 = cell.rows[dy];
        const __m256i& z1 = cell.rows[dy + 2];
        q[2][2 * dy] = difference(low16(z1), low16(below));
        q[2][2 * dy + 1] = difference(high16(z1), high16(below));
        q[2][2 * dy + 4] = difference(low16(above), low16(z0));
        q[2][2 * dy + 5] = difference(high16(above), high16(z0));
    }
    const bool computed[3] = {any(along[0]), alongY, alongZ};
    for (int a = 0; a < 3; ++a) {
        if (!computed[a]) {
            g[a] = _mm256_setzero_ps();
            continue;
        }
        const __m256 c00 = lerp(q[a][0], q[a][1], fx), c10 = lerp(q[a][2], q[a][3], fx);
        const __m256 c01 = lerp(q[a][4], q[a][5], fx), c11 = lerp(q[a][6], q[a][7], fx);
        const __m256 c0 = lerp(c00, c10, fy), c1 = lerp(c01, c11, fy);
        g[a] = lerp(c0, c1, fz);
    }
}

// Indices of voxels (x, y, z) in c.voxels (windowIndex), in 32 bits: the
// window is below 2^31 voxels (packetKernelFits).
__m256i windowIndexPacked(const MarchContext& c, __m256i x, __m256i y, __m256i z) {
    auto local = [&](__m256i v, int a) { return _mm256_sub_epi32(v, _mm256_set1_epi32(int32_t(c.windowLo[a]))); };
    return _mm256_add_epi32(
        local(x, 0), _mm256_add_epi32(_mm256_mullo_epi32(_mm256_set1_epi32(int32_t(c.stride[1])), local(y, 1)),
                                      _mm256_mullo_epi32(_mm256_set1_epi32(int32_t(c.stride[2])), local(z, 2))));
}

// The trilinear value at index positions (x, y, z) inside the volume, as
// RayMarch.cpp's valueAt: cell, fractions, four voxel-pair gathers.
__m256 valueAtPacked(const MarchContext& c, __m256i lanes, __m256 x, __m256 y, __m256 z) {
    const __m256 q[3] = {x, y, z};
    __m256i cell[3];
    __m256 f[3];
    for (int a = 0; a < 3; ++a) {
        cell[a] = _mm256_min_epi32(_mm256_cvttps_epi32(q[a]), _mm256_set1_epi32(int32_t(c.cellMax[a])));
        f[a] = _mm256_sub_ps(q[a], _mm256_cvtepi32_ps(cell[a]));
    }
    const int* voxels = reinterpret_cast<const int*>(c.voxels);
    const int sy = int(c.stride[1]), sz = int(c.stride[2]);
    const __m256i base = windowIndexPacked(c, cell[0], cell[1], cell[2]);
    auto row = [&](int offset) {
        const __m256i pair = _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), voxels,
                                                         _mm256_add_epi32(base, _mm256_set1_epi32(offset)), lanes, 2);
        const __m256i lo = low16(pair);
        return _mm256_add_ps(_mm256_cvtepi32_ps(lo), _mm256_mul_ps(f[0], _mm256_cvtepi32_ps(_mm256_sub_epi32(high16(pair), lo))));
    };
    const __m256 c00 = row(0), c10 = row(sy), c01 = row(sz), c11 = row(sy + sz);
    return lerp(lerp(c00, c10, f[1]), lerp(c01, c11, f[1]), f[2]);
}

// shadingGradient's component a next to a face (RayMarch.cpp's
// fieldComponent): the field's difference one voxel either side along a,
// clamped into the volume, over the span; p is the sample's index position.
__m256 fieldComponent(const MarchContext& c, __m256i lanes, const __m256 p[3], int a) {
    const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
    __m256 hi[3] = {p[0], p[1], p[2]}, lo[3] = {p[0], p[1], p[2]};
    hi[a] = _mm256_min_ps(_mm256_add_ps(p[a], one), _mm256_set1_ps(c.upper[a]));
    lo[a] = _mm256_max_ps(_mm256_sub_ps(p[a], one), zero);
    const __m256 span = _mm256_sub_ps(hi[a], lo[a]);
    const __m256 spanned = _mm256_cmp_ps(span, zero, _CMP_GT_OQ);
    const __m256 difference =
        _mm256_sub_ps(valueAtPacked(c, lanes, hi[0], hi[1], hi[2]), valueAtPacked(c, lanes, lo[0], lo[1], lo[2]));
    return _mm256_and_ps(_mm256_div_ps(difference, _mm256_blendv_ps(one, span, spanned)), spanned);
}

// shadeSample's specularHighlight, eight at once.
__m256 specularHighlight(const MarchShading& m, __m256 cosine) {
    if (const int n = m.wholePower) { // raiseWhole's multiplies
        int bit = 31 - __builtin_clz(unsigned(n));
        __m256 r = cosine;
        while (--bit >= 0) {
            r = _mm256_mul_ps(r, r);
            if (n & (1 << bit))
                r = _mm256_mul_ps(r, cosine);
        }
        return r;
    }
    const __m256 u = _mm256_mul_ps(cosine, _mm256_set1_ps(float(MarchShading::PowerSteps)));
    const __m256i i = _mm256_min_epi32(_mm256_cvttps_epi32(u), _mm256_set1_epi32(MarchShading::PowerSteps - 1));
    const float* power = m.power.data();
    const __m256 p0 = _mm256_i32gather_ps(power, i, 4), p1 = _mm256_i32gather_ps(power + 1, i, 4);
    return _mm256_add_ps(p0, _mm256_mul_ps(_mm256_sub_ps(u, _mm256_cvtepi32_ps(i)), _mm256_sub_ps(p1, p0)));
}

// shadeSample's terms from a gradient in stored units per index step.
PackedShade shadeTerms(const MarchContext& c, __m256 g[3]) {
    const MarchShading& m = *c.shading;
    for (int a = 0; a < 3; ++a)
        g[a] = _mm256_mul_ps(g[a], _mm256_set1_ps(m.inverseSpacing[a]));
    const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
    const __m256 magnitude = _mm256_sqrt_ps(
        _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(g[0], g[0]), _mm256_mul_ps(g[1], g[1])), _mm256_mul_ps(g[2], g[2])));
    const __m256 ramp = _mm256_min_ps(_mm256_mul_ps(magnitude, _mm256_set1_ps(m.inverseFlat)), one);
    const __m256 dotLight = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(g[0], _mm256_set1_ps(m.light[0])),
                                                        _mm256_mul_ps(g[1], _mm256_set1_ps(m.light[1]))),
                                          _mm256_mul_ps(g[2], _mm256_set1_ps(m.light[2])));
    const __m256 lit = _mm256_andnot_ps(_mm256_set1_ps(-0.0f), dotLight);
    const __m256 positive = _mm256_cmp_ps(magnitude, zero, _CMP_GT_OQ);
    const __m256 cosine = _mm256_and_ps(_mm256_min_ps(_mm256_div_ps(lit, _mm256_blendv_ps(one, magnitude, positive)), one), positive);
    const __m256 highlight = specularHighlight(m, cosine);
    PackedShade out{one, zero, one};
    if (m.lit) {
        out.diffuse = _mm256_add_ps(_mm256_set1_ps(m.ambient),
                                    _mm256_mul_ps(_mm256_set1_ps(m.diffuse),
                                                  _mm256_add_ps(_mm256_mul_ps(ramp, cosine), _mm256_sub_ps(one, ramp))));
        out.specular = _mm256_mul_ps(_mm256_mul_ps(_mm256_set1_ps(m.specular), ramp), highlight);
    }
    if (m.opacityByGradient) {
        const __m256 v = _mm256_min_ps(_mm256_mul_ps(magnitude, _mm256_set1_ps(m.opacityScale)),
                                       _mm256_set1_ps(float(MarchShading::OpacitySteps)));
        const __m256i j = _mm256_min_epi32(_mm256_cvttps_epi32(v), _mm256_set1_epi32(MarchShading::OpacitySteps - 1));
        const float* table = m.opacity.data();
        const __m256 t0 = _mm256_i32gather_ps(table, j, 4), t1 = _mm256_i32gather_ps(table + 1, j, 4);
        out.opacity = _mm256_add_ps(t0, _mm256_mul_ps(_mm256_sub_ps(v, _mm256_cvtepi32_ps(j)), _mm256_sub_ps(t1, t0)));
    }
    return out;
}

// Lanes whose cell index v has a voxel below it and two above: 1 <= v and v + 2 <= n - 1.
__m256i inside(__m256i v, int64_t n) {
    return _mm256_and_si256(_mm256_cmpgt_epi32(v, _mm256_setzero_si256()),
                            _mm256_cmpgt_epi32(_mm256_set1_epi32(int32_t(n - 2)), v));
}

// shadeSample's terms for the visible lanes, eight at once, with
// shadingGradient's choice axis by axis and lane by lane: the cell
// components where a lane is inside along an axis, the field's next to a
// face (a sample by the entry face takes the cell's rule along the two other
// axes). False when no lane is visible.
bool shadeVisible(const MarchContext& c, __m256 visible, const CellRows& cell, __m256i cx, __m256i cy, __m256i cz,
                  __m256 fx, __m256 fy, __m256 fz, PackedShade& shade) {
    const __m256i shaded = _mm256_castps_si256(visible);
    if (_mm256_testz_si256(shaded, shaded))
        return false;
    const __m256i along[3] = {_mm256_and_si256(inside(cx, c.n[0]), shaded), _mm256_and_si256(inside(cy, c.n[1]), shaded),
                              _mm256_and_si256(inside(cz, c.n[2]), shaded)};
    __m256 g[3];
    cellComponents(c, along, cell, fx, fy, fz, g);
    const __m256 p[3] = {_mm256_add_ps(_mm256_cvtepi32_ps(cx), fx), _mm256_add_ps(_mm256_cvtepi32_ps(cy), fy),
                         _mm256_add_ps(_mm256_cvtepi32_ps(cz), fz)};
    for (int a = 0; a < 3; ++a) {
        const __m256i face = _mm256_andnot_si256(along[a], shaded);
        if (!_mm256_testz_si256(face, face))
            g[a] = _mm256_blendv_ps(g[a], fieldComponent(c, face, p, a), _mm256_castsi256_ps(face));
    }
    shade = shadeTerms(c, g);
    return true;
}

// Shades the visible lanes' colours, then the same min(colour * diffuse +
// specular, 1) and opacity factor as the scalar kernel.
void shadeLanes(const MarchContext& c, __m256 visible, const CellRows& cell, __m256i cx, __m256i cy, __m256i cz,
                __m256 fx, __m256 fy, __m256 fz, __m256& red, __m256& green, __m256& blue, __m256& alpha) {
    PackedShade shade;
    if (!shadeVisible(c, visible, cell, cx, cy, cz, fx, fy, fz, shade))
        return;
    const __m256 one = _mm256_set1_ps(1.0f), d = shade.diffuse, sp = shade.specular;
    alpha = _mm256_blendv_ps(alpha, _mm256_mul_ps(alpha, shade.opacity), visible);
    red = _mm256_min_ps(_mm256_add_ps(_mm256_mul_ps(red, d), sp), one);
    green = _mm256_min_ps(_mm256_add_ps(_mm256_mul_ps(green, d), sp), one);
    blue = _mm256_min_ps(_mm256_add_ps(_mm256_mul_ps(blue, d), sp), one);
}

} // namespace

namespace {

struct Vec3x4 {
    __m256d x, y, z;
};

__m256d splat(double v) { return _mm256_set1_pd(v); }

// The operations of ViewRays::through and toIndexRay, four rays at a time.
void indexRays4(const IndexTransform& xf, const ViewRays& rays, __m256d px, double py, double dt,
                IndexRay* out) {
    const Camera& cam = rays.camera();
    const Vec3 corner = rays.corner(), xs = rays.xStep(), ys = rays.yStep(), fw = rays.forward();
    const __m256d vpy = splat(py);
    // offset = (corner + px * xStep) - py * yStep
    const Vec3x4 offset{
        _mm256_sub_pd(_mm256_add_pd(splat(corner.x), _mm256_mul_pd(px, splat(xs.x))), _mm256_mul_pd(vpy, splat(ys.x))),
        _mm256_sub_pd(_mm256_add_pd(splat(corner.y), _mm256_mul_pd(px, splat(xs.y))), _mm256_mul_pd(vpy, splat(ys.y))),
        _mm256_sub_pd(_mm256_add_pd(splat(corner.z), _mm256_mul_pd(px, splat(xs.z))), _mm256_mul_pd(vpy, splat(ys.z)))};
    Vec3x4 origin, dir;
    if (cam.parallel) {
        origin = {_mm256_add_pd(splat(cam.position.x), offset.x), _mm256_add_pd(splat(cam.position.y), offset.y),
                  _mm256_add_pd(splat(cam.position.z), offset.z)};
        dir = {splat(fw.x), splat(fw.y), splat(fw.z)};
    } else {
        origin = {splat(cam.position.x), splat(cam.position.y), splat(cam.position.z)};
        const Vec3x4 a{_mm256_add_pd(splat(fw.x), offset.x), _mm256_add_pd(splat(fw.y), offset.y),
                       _mm256_add_pd(splat(fw.z), offset.z)};
        const __m256d n = _mm256_sqrt_pd(_mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(a.x, a.x), _mm256_mul_pd(a.y, a.y)), _mm256_mul_pd(a.z, a.z)));
        const __m256d inv = _mm256_div_pd(splat(1.0), n);
        const __m256d positive = _mm256_cmp_pd(n, _mm256_setzero_pd(), _CMP_GT_OQ);
        dir = {_mm256_blendv_pd(a.x, _mm256_mul_pd(inv, a.x), positive),
               _mm256_blendv_pd(a.y, _mm256_mul_pd(inv, a.y), positive),
               _mm256_blendv_pd(a.z, _mm256_mul_pd(inv, a.z), positive)};
    }
    const Vec3x4 rel{_mm256_sub_pd(origin.x, splat(xf.origin.x)), _mm256_sub_pd(origin.y, splat(xf.origin.y)),
                     _mm256_sub_pd(origin.z, splat(xf.origin.z))};
    __m256d o[3], d[3];
    for (int r = 0; r < 3; ++r) {
        o[r] = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(splat(xf.m[r][0]), rel.x), _mm256_mul_pd(splat(xf.m[r][1]), rel.y)),
                             _mm256_mul_pd(splat(xf.m[r][2]), rel.z));
        d[r] = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(splat(xf.m[r][0]), dir.x), _mm256_mul_pd(splat(xf.m[r][1]), dir.y)),
                             _mm256_mul_pd(splat(xf.m[r][2]), dir.z));
    }
    __m256d tEnter = _mm256_setzero_pd(), tExit = splat(__builtin_inf());
    const __m256d zero = _mm256_setzero_pd();
    for (int a = 0; a < 3; ++a) {
        const __m256d hi = splat(double(xf.dims[a] - 1));
        const __m256d still = _mm256_cmp_pd(d[a], zero, _CMP_EQ_OQ);
        const __m256d outside = _mm256_or_pd(_mm256_cmp_pd(o[a], zero, _CMP_LT_OQ), _mm256_cmp_pd(o[a], hi, _CMP_GT_OQ));
        const __m256d inv = _mm256_div_pd(splat(1.0), d[a]);
        __m256d t0 = _mm256_mul_pd(_mm256_sub_pd(zero, o[a]), inv);
        __m256d t1 = _mm256_mul_pd(_mm256_sub_pd(hi, o[a]), inv);
        const __m256d swap = _mm256_cmp_pd(t0, t1, _CMP_GT_OQ);
        const __m256d lo = _mm256_blendv_pd(t0, t1, swap), up = _mm256_blendv_pd(t1, t0, swap);
        // std::max(tEnter, lo) and std::min(tExit, up), exactly
        const __m256d entered = _mm256_blendv_pd(tEnter, lo, _mm256_cmp_pd(tEnter, lo, _CMP_LT_OQ));
        const __m256d exited = _mm256_blendv_pd(tExit, up, _mm256_cmp_pd(up, tExit, _CMP_LT_OQ));
        tEnter = _mm256_blendv_pd(entered, tEnter, still);
        tExit = _mm256_blendv_pd(exited, _mm256_blendv_pd(tExit, splat(-1.0), outside), still);
    }
    const __m256d perStep = splat(1.0 / dt);
    const __m256d vEnterSteps = _mm256_mul_pd(tEnter, perStep), vExitSteps = _mm256_mul_pd(tExit, perStep);
    alignas(32) double enter[4], exit[4], enterSteps[4], exitSteps[4], kb[4], ke[4];
    _mm256_store_pd(enter, tEnter);
    _mm256_store_pd(exit, tExit);
    _mm256_store_pd(enterSteps, vEnterSteps);
    _mm256_store_pd(exitSteps, vExitSteps);
    _mm256_store_pd(kb, _mm256_round_pd(vEnterSteps, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC));
    _mm256_store_pd(ke, _mm256_round_pd(vExitSteps, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC));
    alignas(16) float of[3][4], df[3][4];
    for (int a = 0; a < 3; ++a) {
        _mm_store_ps(of[a], _mm256_cvtpd_ps(o[a]));
        _mm_store_ps(df[a], _mm256_cvtpd_ps(d[a]));
    }
    for (int l = 0; l < 4; ++l) {
        IndexRay& r = out[l];
        r = IndexRay{};
        for (int a = 0; a < 3; ++a) {
            r.o[a] = of[a][l];
            r.d[a] = df[a][l];
        }
        if (!(exit[l] >= enter[l])) {
            r.kBegin = 1;
            r.kEnd = 0;
        } else {
            r.kBegin = int64_t(kb[l]);
            r.kEnd = int64_t(ke[l]);
            setFaceLengths(r, enterSteps[l], exitSteps[l], dt);
        }
    }
}

} // namespace

void indexRays8(const IndexTransform& transform, const ViewRays& rays, double x0, double subX, double y,
                double dt, IndexRay out[8]) {
    // px = x0 + i + subX, summed in this order like the scalar caller does.
    const __m256d base = _mm256_set1_pd(x0);
    const __m256d sub = _mm256_set1_pd(subX);
    indexRays4(transform, rays, _mm256_add_pd(_mm256_add_pd(base, _mm256_setr_pd(0, 1, 2, 3)), sub), y, dt, out);
    indexRays4(transform, rays, _mm256_add_pd(_mm256_add_pd(base, _mm256_setr_pd(4, 5, 6, 7)), sub), y, dt, out + 4);
}

namespace {

int laneCount(__m256i lanes) { return __builtin_popcount(unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(lanes)))); }

// What both packet marchers share: the eight rays in registers, where each
// lane's sample k lies, its cell and voxel pairs, the trilinear value, the
// prefetch, and the jump out of a clear box.
struct Packet {
    const MarchContext& c;
    const IndexRay* rays;
    __m256 ox, oy, oz, dx, dy, dz, invX, invY, invZ, enterT, exitT, enterLength, exitLength;
    __m256i kBegin, kEnd, kFirst, kLast, octantBase;
    __m256i adjacentSteps; // lanes whose step moves at most a block along every axis
    __m256 dt, perStep, upX, upY, upZ;
    __m256i cellMaxX, cellMaxY, cellMaxZ;
    const int* voxels;
    int sy, sz;

    Packet(const MarchContext& context, const IndexRay r[8]) : c(context), rays(r) {
        alignas(32) float o[3][8], d[3][8], enter[8], exit[8], enterLen[8], exitLen[8];
        alignas(32) int32_t begin[8], end[8], first[8], last[8];
        for (int l = 0; l < 8; ++l) {
            for (int a = 0; a < 3; ++a) {
                o[a][l] = r[l].o[a];
                d[a][l] = r[l].d[a];
            }
            const bool empty = r[l].kBegin > r[l].kEnd;
            begin[l] = empty ? 1 : int32_t(r[l].kBegin); // the caller keeps k inside +-2^30
            end[l] = empty ? 0 : int32_t(r[l].kEnd);
            first[l] = empty ? 1 : int32_t(firstSample(r[l]));
            last[l] = empty ? 0 : int32_t(lastSample(r[l]));
            enter[l] = r[l].enterT;
            exit[l] = r[l].exitT;
            enterLen[l] = r[l].enterLength;
            exitLen[l] = r[l].exitLength;
        }
        ox = _mm256_load_ps(o[0]);
        oy = _mm256_load_ps(o[1]);
        oz = _mm256_load_ps(o[2]);
        dx = _mm256_load_ps(d[0]);
        dy = _mm256_load_ps(d[1]);
        dz = _mm256_load_ps(d[2]);
        kBegin = _mm256_load_si256(reinterpret_cast<const __m256i*>(begin));
        kEnd = _mm256_load_si256(reinterpret_cast<const __m256i*>(end));
        kFirst = _mm256_load_si256(reinterpret_cast<const __m256i*>(first));
        kLast = _mm256_load_si256(reinterpret_cast<const __m256i*>(last));
        enterT = _mm256_load_ps(enter);
        exitT = _mm256_load_ps(exit);
        enterLength = _mm256_load_ps(enterLen);
        exitLength = _mm256_load_ps(exitLen);
        const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
        const __m256i oneI = _mm256_set1_epi32(1);
        // Each lane's direction octant (bit 0: +x, 1: +y, 2: +z), as EmptySpaceMap::octantOf.
        const __m256i octant = _mm256_or_si256(
            _mm256_or_si256(_mm256_and_si256(_mm256_castps_si256(_mm256_cmp_ps(dx, zero, _CMP_GT_OQ)), oneI),
                            _mm256_and_si256(_mm256_castps_si256(_mm256_cmp_ps(dy, zero, _CMP_GT_OQ)), _mm256_set1_epi32(2))),
            _mm256_and_si256(_mm256_castps_si256(_mm256_cmp_ps(dz, zero, _CMP_GT_OQ)), _mm256_set1_epi32(4)));
        octantBase = _mm256_mullo_epi32(octant, _mm256_set1_epi32(int32_t(c.blockCount)));
        alignas(32) int32_t adjacent[8];
        for (int l = 0; l < 8; ++l)
            adjacent[l] = stepsStayAdjacent(context, r[l]) ? -1 : 0;
        adjacentSteps = _mm256_load_si256(reinterpret_cast<const __m256i*>(adjacent));
        invX = _mm256_div_ps(one, dx);
        invY = _mm256_div_ps(one, dy);
        invZ = _mm256_div_ps(one, dz);
        dt = _mm256_set1_ps(c.dt);
        perStep = _mm256_set1_ps(1.0f / c.dt);
        upX = _mm256_set1_ps(c.upper[0]);
        upY = _mm256_set1_ps(c.upper[1]);
        upZ = _mm256_set1_ps(c.upper[2]);
        cellMaxX = _mm256_set1_epi32(int32_t(c.cellMax[0]));
        cellMaxY = _mm256_set1_epi32(int32_t(c.cellMax[1]));
        cellMaxZ = _mm256_set1_epi32(int32_t(c.cellMax[2]));
        voxels = reinterpret_cast<const int*>(c.voxels);
        sy = int(c.stride[1]);
        sz = int(c.stride[2]);
    }

    // Where each lane's sample at ray parameter t lies, clamped into the
    // volume, its cell, and the index of the cell's first voxel.
    static __m256 position(__m256 t, __m256 o, __m256 d, __m256 up) {
        return _mm256_min_ps(_mm256_max_ps(_mm256_add_ps(o, _mm256_mul_ps(t, d)), _mm256_setzero_ps()), up);
    }
    static __m256i cellOf(__m256 p, __m256i cellMax) { return _mm256_min_epi32(_mm256_cvttps_epi32(p), cellMax); }
    __m256i voxelIndex(__m256i cx, __m256i cy, __m256i cz) const { return windowIndexPacked(c, cx, cy, cz); }
    // sampleT: the face samples sit just before kBegin and after kEnd.
    __m256 sampleT(__m256i k) const {
        const __m256i beforeBegin = _mm256_cmpgt_epi32(kBegin, k), afterEnd = _mm256_cmpgt_epi32(k, kEnd);
        return _mm256_blendv_ps(
            _mm256_blendv_ps(_mm256_mul_ps(_mm256_cvtepi32_ps(k), dt), enterT, _mm256_castsi256_ps(beforeBegin)),
            exitT, _mm256_castsi256_ps(afterEnd));
    }

    // About half the marching time went into waiting on the first voxel
    // gather. Fetching the lines of the sample two steps on while this one is
    // worked on made paper and angio 720x380 about 10 % faster side by side;
    // one or four steps bought less, and so did also fetching the y + 1 lines
    // or the distance entries.
    // A shaded sample also reads the rows around its cell. Walking an axial
    // view down the image, the row at y - 1 is the one no earlier ray has
    // touched: its gather alone took a third of the shading time. Fetching
    // it for every lane, and the cell's other neighbour rows for the packet's
    // two end lanes (the lanes between share their lines), made paper's
    // shaded frame about 10 % faster single-threaded, side by side.
    static constexpr int PrefetchSteps = 2;
    void prefetchAhead(__m256i kNow, __m256i lanes) const {
        const __m256 t = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_add_epi32(kNow, _mm256_set1_epi32(PrefetchSteps))), dt);
        alignas(32) int32_t index[8];
        _mm256_store_si256(reinterpret_cast<__m256i*>(index),
                           voxelIndex(cellOf(position(t, ox, dx, upX), cellMaxX), cellOf(position(t, oy, dy, upY), cellMaxY),
                                      cellOf(position(t, oz, dz, upZ), cellMaxZ)));
        const int mask = _mm256_movemask_ps(_mm256_castsi256_ps(lanes));
        // Two steps on may lie outside a window: a prefetch does not fault,
        // and the address is formed without pointer arithmetic.
        const uintptr_t base = reinterpret_cast<uintptr_t>(c.voxels);
        for (int l = 0; l < 8; ++l)
            if (mask & (1 << l)) {
                const uintptr_t at = base + uintptr_t(2 * intptr_t(index[l]));
                _mm_prefetch(reinterpret_cast<const char*>(at), _MM_HINT_T0);
                _mm_prefetch(reinterpret_cast<const char*>(at + uintptr_t(2 * intptr_t(sz))), _MM_HINT_T0);
                if (c.shading)
                    prefetchNeighbourRows(at, l == 0 || l == 7);
            }
    }

    // Each 32-bit gather brings a voxel and its +x neighbour.
    void pairRows(CellRows& rows, __m256i lanes) const {
        const int offset[4] = {0, sy, sz, sy + sz};
        for (int r = 0; r < 4; ++r)
            rows.rows[r] = _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), voxels,
                                                       _mm256_add_epi32(rows.base, _mm256_set1_epi32(offset[r])), lanes, 2);
    }
    // Each 64-bit gather brings v(x - 1) ... v(x + 2), for the lanes with a
    // voxel on either side along x; the others read the pair as pairRows. A
    // shaded sample then needs no gather for its x differences, 8 of the 16
    // its gradient took.
    void wideRows(CellRows& rows, __m256i cx, __m256i lanes) const {
        const __m256i wide = _mm256_and_si256(lanes, inside(cx, c.n[0]));
        const __m256i narrow = _mm256_andnot_si256(wide, lanes);
        const bool anyNarrow = !_mm256_testz_si256(narrow, narrow);
        const __m256i maskLo = _mm256_cvtepi32_epi64(_mm256_castsi256_si128(wide));
        const __m256i maskHi = _mm256_cvtepi32_epi64(_mm256_extracti128_si256(wide, 1));
        const __m256i split = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7); // even dwords low, odd high
        const auto* quads = reinterpret_cast<const long long*>(voxels);
        const int offset[4] = {0, sy, sz, sy + sz};
        for (int r = 0; r < 4; ++r) {
            const __m256i at = _mm256_add_epi32(rows.base, _mm256_set1_epi32(offset[r] - 1));
            const __m256i lo = _mm256_permutevar8x32_epi32(
                _mm256_mask_i32gather_epi64(_mm256_setzero_si256(), quads, _mm256_castsi256_si128(at), maskLo, 2), split);
            const __m256i hi = _mm256_permutevar8x32_epi32(
                _mm256_mask_i32gather_epi64(_mm256_setzero_si256(), quads, _mm256_extracti128_si256(at, 1), maskHi, 2),
                split);
            const __m256i even = _mm256_permute2x128_si256(lo, hi, 0x20); // v(x - 1) | v(x) << 16
            const __m256i odd = _mm256_permute2x128_si256(lo, hi, 0x31);  // v(x + 1) | v(x + 2) << 16
            rows.rows[r] = _mm256_or_si256(_mm256_srli_epi32(even, 16), _mm256_slli_epi32(odd, 16));
            rows.below[r] = low16(even);
            rows.above[r] = high16(odd);
            if (anyNarrow)
                rows.rows[r] = _mm256_mask_i32gather_epi32(
                    rows.rows[r], voxels, _mm256_add_epi32(rows.base, _mm256_set1_epi32(offset[r])), narrow, 2);
        }
    }

    void prefetchNeighbourRows(uintptr_t at, bool allRows) const {
        const intptr_t rows[] = {-sy, sz - sy, sy, sy + sz, 2 * sy, 2 * sy + sz, -sz, sy - sz, 2 * sz, sy + 2 * sz};
        for (int r = 0; r < (allRows ? 10 : 2); ++r)
            _mm_prefetch(reinterpret_cast<const char*>(at + uintptr_t(2 * rows[r])), _MM_HINT_T0);
    }

    // One sample per lane of `lanes`: where it lies and its voxel pairs.
    struct Sample {
        __m256 px, py, pz, fx, fy, fz;
        __m256i cx, cy, cz;
        CellRows rows;
    };
    Sample locate(__m256 t) const {
        Sample p;
        p.px = position(t, ox, dx, upX);
        p.py = position(t, oy, dy, upY);
        p.pz = position(t, oz, dz, upZ);
        p.cx = cellOf(p.px, cellMaxX);
        p.cy = cellOf(p.py, cellMaxY);
        p.cz = cellOf(p.pz, cellMaxZ);
        return p;
    }
    // The cell's rows for the lanes of `lanes` (others read nothing), as
    // pairRows, or wide (wideRows) when shadeVisible will take the gradient
    // from them. Returns the trilinear value.
    __m256 value(Sample& p, __m256i lanes, bool forGradient) const {
        p.rows.base = voxelIndex(p.cx, p.cy, p.cz);
        if (forGradient)
            wideRows(p.rows, p.cx, lanes);
        else
            pairRows(p.rows, lanes);
        return interpolate(p);
    }
    // As value, but a lane whose cell is that of `a` (within aLanes) or of
    // `b` (within bLanes), read alike, takes that sample's rows. On steep a
    // third of a refined segment's sub-sample lanes lie in the cell of one
    // of its ends, and a quarter of the sub-samples need no gather at all.
    __m256 valueSharing(Sample& p, __m256i lanes, bool forGradient, const Sample& a, __m256i aLanes, const Sample& b,
                        __m256i bLanes) const {
        auto sameCell = [&](const Sample& q, __m256i within) {
            const __m256i xy = _mm256_and_si256(_mm256_cmpeq_epi32(p.cx, q.cx), _mm256_cmpeq_epi32(p.cy, q.cy));
            const __m256i xyz = _mm256_and_si256(xy, _mm256_cmpeq_epi32(p.cz, q.cz));
            return _mm256_and_si256(xyz, _mm256_and_si256(within, lanes));
        };
        const __m256i fromA = sameCell(a, aLanes), fromB = _mm256_andnot_si256(fromA, sameCell(b, bLanes));
        const __m256i gather = _mm256_andnot_si256(_mm256_or_si256(fromA, fromB), lanes);
        const bool gathers = !_mm256_testz_si256(gather, gather);
        if (!gathers)
            p.rows = a.rows;
        p.rows.base = voxelIndex(p.cx, p.cy, p.cz);
        if (gathers && forGradient)
            wideRows(p.rows, p.cx, gather);
        else if (gathers)
            pairRows(p.rows, gather);
        auto take = [&](const CellRows& from, __m256i mask) {
            if (_mm256_testz_si256(mask, mask))
                return;
            for (int r = 0; r < 4; ++r) {
                p.rows.rows[r] = _mm256_blendv_epi8(p.rows.rows[r], from.rows[r], mask);
                if (forGradient) {
                    p.rows.below[r] = _mm256_blendv_epi8(p.rows.below[r], from.below[r], mask);
                    p.rows.above[r] = _mm256_blendv_epi8(p.rows.above[r], from.above[r], mask);
                }
            }
        };
        take(a.rows, fromA);
        take(b.rows, fromB);
        return interpolate(p);
    }
    // The trilinear value of each lane from the rows in p.
    __m256 interpolate(Sample& p) const {
        p.fx = _mm256_sub_ps(p.px, _mm256_cvtepi32_ps(p.cx));
        p.fy = _mm256_sub_ps(p.py, _mm256_cvtepi32_ps(p.cy));
        p.fz = _mm256_sub_ps(p.pz, _mm256_cvtepi32_ps(p.cz));
        auto lerpX = [&](__m256i g) {
            const __m256i lo = low16(g), hi = high16(g);
            return _mm256_add_ps(_mm256_cvtepi32_ps(lo), _mm256_mul_ps(p.fx, _mm256_cvtepi32_ps(_mm256_sub_epi32(hi, lo))));
        };
        const __m256 c00 = lerpX(p.rows.rows[0]), c10 = lerpX(p.rows.rows[1]);
        const __m256 c01 = lerpX(p.rows.rows[2]), c11 = lerpX(p.rows.rows[3]);
        const __m256 c0 = _mm256_add_ps(c00, _mm256_mul_ps(p.fy, _mm256_sub_ps(c10, c00)));
        const __m256 c1 = _mm256_add_ps(c01, _mm256_mul_ps(p.fy, _mm256_sub_ps(c11, c01)));
        return _mm256_add_ps(c0, _mm256_mul_ps(p.fz, _mm256_sub_ps(c1, c0)));
    }

    __m256i blockOf(__m256i cx, __m256i cy, __m256i cz) const {
        const __m256i bdx = _mm256_set1_epi32(int32_t(c.blockDims[0])), bdy = _mm256_set1_epi32(int32_t(c.blockDims[1]));
        return _mm256_add_epi32(
            _mm256_srai_epi32(cx, MinMaxBlocks::BlockShift),
            _mm256_mullo_epi32(bdx, _mm256_add_epi32(_mm256_srai_epi32(cy, MinMaxBlocks::BlockShift),
                                                     _mm256_mullo_epi32(bdy, _mm256_srai_epi32(cz, MinMaxBlocks::BlockShift)))));
    }

    // Each lane's block's range of stored values (blockRange), for `lanes`.
    void blockRanges(const Sample& p, __m256i lanes, __m256& lo, __m256& hi) const {
        const __m256i r = _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), reinterpret_cast<const int*>(c.blockRanges),
                                                      blockOf(p.cx, p.cy, p.cz), lanes, 4);
        lo = _mm256_blendv_ps(lo, _mm256_cvtepi32_ps(_mm256_srai_epi32(_mm256_slli_epi32(r, 16), 16)), _mm256_castsi256_ps(lanes));
        hi = _mm256_blendv_ps(hi, _mm256_cvtepi32_ps(_mm256_srai_epi32(r, 16)), _mm256_castsi256_ps(lanes));
    }

    // Each lane's last block and its distance entry. A step is shorter than a
    // block, so a lane often stays in the block of its step before, whose
    // entry is the same (a lane's octant never changes) and is not read
    // again: the packets of paper and paper-vhf skip 16-19 % of their
    // distance gathers, and the rest read only the lanes that moved. (Time:
    // within this machine's noise.)
    struct DistanceMemo {
        __m256i block, dist;
    };
    static DistanceMemo noBlocksYet() { return {_mm256_set1_epi32(-1), _mm256_setzero_si256()}; }

    // For `live` lanes in a clear block: the next sample index past their
    // clear cube (in `next`, others keep theirs); returns the clear lanes.
    __m256i clearJump(const Sample& p, __m256i live, __m256i& next, DistanceMemo& memo) const {
        const __m256i block = blockOf(p.cx, p.cy, p.cz);
        const __m256i moved = _mm256_andnot_si256(_mm256_cmpeq_epi32(block, memo.block), live);
        if (!_mm256_testz_si256(moved, moved)) {
            // The distance map is padded, so 4-byte reads of the last entry stay inside.
            const __m256i read = _mm256_and_si256(
                _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), reinterpret_cast<const int*>(c.distance),
                                            _mm256_add_epi32(octantBase, block), moved, 1),
                _mm256_set1_epi32(0xff));
            memo.dist = _mm256_blendv_epi8(memo.dist, read, moved);
            memo.block = _mm256_blendv_epi8(memo.block, block, moved);
        }
        const __m256i dist = memo.dist;
        const __m256i clear = _mm256_and_si256(_mm256_cmpgt_epi32(dist, _mm256_setzero_si256()), live);
        if (_mm256_testz_si256(clear, clear))
            return clear;
        // Clear lanes jump to where they leave their clear cube. Any
        // conservative jump gives the same pixels (skipped samples are
        // clear), so this need not match skipEmptyBox bit for bit.
        const __m256 tExit = _mm256_min_ps(
            _mm256_min_ps(emptyBoxExit(p.cx, dist, ox, dx, invX), emptyBoxExit(p.cy, dist, oy, dy, invY)),
            emptyBoxExit(p.cz, dist, oz, dz, invZ));
        const __m256 kExit = _mm256_min_ps(_mm256_floor_ps(_mm256_mul_ps(tExit, perStep)), _mm256_set1_ps(1e9f));
        const __m256i oneI = _mm256_set1_epi32(1);
        __m256i jump = _mm256_add_epi32(_mm256_cvttps_epi32(kExit), oneI);
        // No further than the exit face sample, which a lane on it passes.
        jump = _mm256_max_epi32(_mm256_min_epi32(jump, _mm256_add_epi32(kEnd, oneI)), next);
        next = _mm256_blendv_epi8(next, jump, clear);
        return clear;
    }

    // segmentLength of each lane's segment into sample k (k past the lane's first sample).
    __m256 segmentLengths(__m256i k) const {
        const __m256 two = _mm256_set1_ps(2.0f);
        const __m256 atEnter = _mm256_castsi256_ps(_mm256_cmpeq_epi32(k, kBegin));
        const __m256 pastExit = _mm256_castsi256_ps(_mm256_cmpgt_epi32(k, kEnd));
        return _mm256_blendv_ps(
            _mm256_blendv_ps(_mm256_set1_ps(1.0f), _mm256_mul_ps(two, exitLength), pastExit),
            _mm256_mul_ps(two, enterLength), _mm256_andnot_ps(_mm256_cmp_ps(enterLength, _mm256_setzero_ps(), _CMP_EQ_OQ), atEnter));
    }

    // Lanes that still march: not stopped early and not past their last sample.
    __m256i liveLanes(__m256i k, __m256i done) const {
        return _mm256_andnot_si256(_mm256_or_si256(done, _mm256_cmpgt_epi32(k, kLast)), _mm256_set1_epi32(-1));
    }
};

void store(const __m256 acc[4], Rgba out[8]) {
    alignas(32) float v[4][8];
    for (int ch = 0; ch < 4; ++ch)
        _mm256_store_ps(v[ch], acc[ch]);
    for (int l = 0; l < 8; ++l)
        out[l] = {v[0][l], v[1][l], v[2][l], v[3][l]};
}

// The post-classified opacity and colour of each lane's value (composite's reads).
void classify(const MarchContext& c, __m256 value, __m256& alpha, __m256& red, __m256& green, __m256& blue) {
    const ClassifiedPair* table = c.table;
    const __m256 u = _mm256_max_ps(_mm256_sub_ps(value, _mm256_set1_ps(c.storedMin)), _mm256_setzero_ps());
    const __m256i i = _mm256_min_epi32(_mm256_cvttps_epi32(u), _mm256_set1_epi32(c.tableLast - 1));
    const __m256 w = _mm256_sub_ps(u, _mm256_cvtepi32_ps(i));
    // One 32-byte row per lane, transposed into one register per channel end.
    alignas(32) int32_t rows[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(rows), i);
    __m256 t0 = _mm256_load_ps(&table[rows[0]].a0), t1 = _mm256_load_ps(&table[rows[1]].a0);
    __m256 t2 = _mm256_load_ps(&table[rows[2]].a0), t3 = _mm256_load_ps(&table[rows[3]].a0);
    __m256 t4 = _mm256_load_ps(&table[rows[4]].a0), t5 = _mm256_load_ps(&table[rows[5]].a0);
    __m256 t6 = _mm256_load_ps(&table[rows[6]].a0), t7 = _mm256_load_ps(&table[rows[7]].a0);
    transpose8(t0, t1, t2, t3, t4, t5, t6, t7); // t0 = a0 of lanes 0..7, t1 = a1, t2 = r0, ...
    auto channel = [&](__m256 v0, __m256 v1) { return _mm256_add_ps(v0, _mm256_mul_ps(w, _mm256_sub_ps(v1, v0))); };
    alpha = channel(t0, t1);
    red = channel(t2, t3);
    green = channel(t4, t5);
    blue = channel(t6, t7);
}

// Post-classified samples (marchScalar's composite).
void marchSamples8(const MarchContext& c, const IndexRay rays[8], Rgba out[8], MarchCounters& counters) {
    const Packet p(c, rays);
    const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
    const __m256i oneI = _mm256_set1_epi32(1);
    const __m256 opaque = _mm256_set1_ps(c.opaque);
    // Every lane walks its own samples: a lane in a clear block jumps on while
    // the others sample, so a packet takes as many steps as its longest ray
    // needs, not as many as all its rays together.
    __m256i k = p.kFirst;
    __m256 acc[4] = {zero, zero, zero, zero};
    __m256i done = _mm256_setzero_si256(); // lanes stopped by early termination
    Packet::DistanceMemo distances = Packet::noBlocksYet();
    for (;;) {
        const __m256i live = p.liveLanes(k, done);
        if (_mm256_testz_si256(live, live))
            break;
        Packet::Sample at = p.locate(p.sampleT(k));
        const __m256i kNow = k;
        // Lanes that take a sample: the live ones outside clear blocks (a
        // sample in a clear block has opacity 0; leaving it out changes nothing).
        __m256i sampled = live, next = _mm256_add_epi32(k, oneI);
        if (c.distance) {
            const __m256i clear = p.clearJump(at, live, next, distances);
            counters.skips += laneCount(clear);
            sampled = _mm256_andnot_si256(clear, live);
        }
        k = next;
        if (_mm256_testz_si256(sampled, sampled))
            continue;
        p.prefetchAhead(kNow, sampled);
        const __m256 value = p.value(at, sampled, c.shading != nullptr);
        counters.samples += laneCount(sampled);

        __m256 alpha, red, green, blue;
        classify(c, value, alpha, red, green, blue);
        // Face samples and the first and last t_k: the few lanes there take
        // sampleOpacity's scalar path.
        const __m256i inner = _mm256_and_si256(_mm256_cmpgt_epi32(kNow, p.kBegin), _mm256_cmpgt_epi32(p.kEnd, kNow));
        const __m256i atFace = _mm256_andnot_si256(inner, sampled);
        if (const int faceLanes = _mm256_movemask_ps(_mm256_castsi256_ps(atFace))) {
            alignas(32) float a[8];
            alignas(32) int32_t ks[8];
            _mm256_store_ps(a, alpha);
            _mm256_store_si256(reinterpret_cast<__m256i*>(ks), kNow);
            for (int l = 0; l < 8; ++l)
                if (faceLanes & (1 << l))
                    a[l] = sampleOpacity(rays[l], ks[l], a[l]);
            alpha = _mm256_load_ps(a);
        }
        __m256 visible = _mm256_and_ps(_mm256_cmp_ps(alpha, zero, _CMP_GT_OQ), _mm256_castsi256_ps(sampled));
        if (c.shading) {
            shadeLanes(c, visible, at.rows, at.cx, at.cy, at.cz, at.fx, at.fy, at.fz, red, green, blue, alpha);
            visible = _mm256_and_ps(visible, _mm256_cmp_ps(alpha, zero, _CMP_GT_OQ)); // gradient opacity may clear it
        }
        const __m256 weight = _mm256_mul_ps(_mm256_sub_ps(one, acc[3]), alpha);
        acc[0] = _mm256_blendv_ps(acc[0], _mm256_add_ps(acc[0], _mm256_mul_ps(weight, red)), visible);
        acc[1] = _mm256_blendv_ps(acc[1], _mm256_add_ps(acc[1], _mm256_mul_ps(weight, green)), visible);
        acc[2] = _mm256_blendv_ps(acc[2], _mm256_add_ps(acc[2], _mm256_mul_ps(weight, blue)), visible);
        acc[3] = _mm256_blendv_ps(acc[3], _mm256_add_ps(acc[3], weight), visible);
        const __m256 stop = _mm256_and_ps(_mm256_cmp_ps(acc[3], opaque, _CMP_GE_OQ), visible);
        done = _mm256_or_si256(done, _mm256_castps_si256(stop));
    }
    store(acc, out);
}

// The segment table's bilinear read for (front, back) of every lane, as
// segmentAt: out = opacity, red, green, blue (premultiplied).
void segmentsAt(const MarchContext& c, __m256 front, __m256 back, __m256 out[4]) {
    const __m256 zero = _mm256_setzero_ps(), lowest = _mm256_set1_ps(c.storedMin);
    const __m256 inverseBin = _mm256_set1_ps(c.segmentInverseBin);
    const __m256i last = _mm256_set1_epi32(c.segmentPoints - 2);
    const __m256 uf = _mm256_mul_ps(_mm256_max_ps(_mm256_sub_ps(front, lowest), zero), inverseBin);
    const __m256 ub = _mm256_mul_ps(_mm256_max_ps(_mm256_sub_ps(back, lowest), zero), inverseBin);
    const __m256i i = _mm256_min_epi32(_mm256_cvttps_epi32(uf), last), j = _mm256_min_epi32(_mm256_cvttps_epi32(ub), last);
    const __m256 wf = _mm256_sub_ps(uf, _mm256_cvtepi32_ps(i)), wb = _mm256_sub_ps(ub, _mm256_cvtepi32_ps(j));
    alignas(32) int32_t rows[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(rows),
                       _mm256_add_epi32(_mm256_mullo_epi32(i, _mm256_set1_epi32(c.segmentPoints)), j));
    const int64_t rowStride = c.segmentPoints;
    // Entries j and j + 1 of rows i (front) and i + 1, then transposed: f[ch]
    // holds channel ch at j, f[ch + 4] at j + 1.
    __m256 f[8], b[8];
    for (int l = 0; l < 8; ++l) {
        f[l] = _mm256_loadu_ps(&c.segments[rows[l]].opacity);
        b[l] = _mm256_loadu_ps(&c.segments[rows[l] + rowStride].opacity);
    }
    transpose8(f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7]);
    transpose8(b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]);
    for (int ch = 0; ch < 4; ++ch) {
        const __m256 x0 = lerp(f[ch], f[ch + 4], wb), x1 = lerp(b[ch], b[ch + 4], wb);
        out[ch] = lerp(x0, x1, wf);
    }
}

// refinesSegment for each lane's range lo .. hi, within `lanes`.
__m256i refineFlags(const MarchContext& c, __m256 lo, __m256 hi, __m256i lanes) {
    const __m256 zero = _mm256_setzero_ps(), lowest = _mm256_set1_ps(c.storedMin);
    const __m256 inverseBin = _mm256_set1_ps(c.refineInverseBin);
    const __m256i last = _mm256_set1_epi32(c.refinePoints - 2);
    auto binOf = [&](__m256 v) {
        const __m256 u = _mm256_mul_ps(_mm256_max_ps(_mm256_sub_ps(v, lowest), zero), inverseBin);
        return _mm256_min_epi32(_mm256_cvttps_epi32(u), last);
    };
    const __m256i i = binOf(lo), j = binOf(hi);
    // Lanes whose bins lie in one flat run need no flag (i <= j).
    for (int r = 0; r < c.flatRunCount; ++r) {
        const __m256i outside = _mm256_or_si256(_mm256_cmpgt_epi32(_mm256_set1_epi32(c.flatFirst[r]), i),
                                                _mm256_cmpgt_epi32(j, _mm256_set1_epi32(c.flatLast[r])));
        lanes = _mm256_and_si256(lanes, outside);
    }
    if (_mm256_testz_si256(lanes, lanes))
        return lanes;
    const __m256i cell = _mm256_add_epi32(_mm256_mullo_epi32(i, _mm256_set1_epi32(c.refinePoints - 1)), j);
    // The flags are padded, so 4-byte reads of the last one stay inside.
    const __m256i flags = _mm256_and_si256(
        _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), reinterpret_cast<const int*>(c.refine), cell, lanes, 1),
        _mm256_set1_epi32(0xff));
    return _mm256_andnot_si256(_mm256_cmpeq_epi32(flags, _mm256_setzero_si256()), lanes);
}

// Lanes of `lanes` whose segment into sample k comes from or goes to a face
// sample: their opacity becomes segmentOpacity's for segmentLength, colour
// scaled with it (e: opacity, premultiplied colour).
void faceLengths(const IndexRay rays[8], __m256i k, __m256i lanes, __m256* e) {
    const int faceLanes = _mm256_movemask_ps(_mm256_castsi256_ps(lanes));
    if (!faceLanes)
        return;
    alignas(32) float a[8], scale[8];
    alignas(32) int32_t ks[8];
    _mm256_store_ps(a, e[0]);
    _mm256_store_si256(reinterpret_cast<__m256i*>(ks), k);
    for (int l = 0; l < 8; ++l) {
        scale[l] = 1.0f;
        const float length = (faceLanes & (1 << l)) ? segmentLength(rays[l], ks[l]) : 1.0f;
        if (length != 1.0f) {
            const float opacity = segmentOpacity(a[l], length);
            scale[l] = a[l] > 0.0f ? opacity / a[l] : 0.0f;
            a[l] = opacity;
        }
    }
    e[0] = _mm256_load_ps(a);
    const __m256 s = _mm256_load_ps(scale);
    for (int ch = 1; ch < 4; ++ch)
        e[ch] = _mm256_mul_ps(e[ch], s);
}

// compositePart for the lanes of `lanes`, each for its `length` (steps),
// `visible` gaining the lanes that showed.
void compositeParts(const MarchContext& c, __m256i lanes, __m256 length, const __m256 h[5], __m256 acc[4],
                    __m256& visible) {
    const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
    const __m256i some = _mm256_and_si256(lanes, _mm256_castps_si256(_mm256_cmp_ps(length, zero, _CMP_GT_OQ)));
    if (_mm256_testz_si256(some, some))
        return;
    // partOpacity: half a step by the square root, whole steps as they are, others lane by lane.
    __m256 alpha = _mm256_blendv_ps(h[0], _mm256_sub_ps(one, _mm256_sqrt_ps(_mm256_sub_ps(one, h[0]))),
                                    _mm256_cmp_ps(length, _mm256_set1_ps(0.5f), _CMP_EQ_OQ));
    const __m256 odd = _mm256_andnot_ps(_mm256_or_ps(_mm256_cmp_ps(length, one, _CMP_EQ_OQ),
                                                     _mm256_cmp_ps(length, _mm256_set1_ps(0.5f), _CMP_EQ_OQ)),
                                        _mm256_castsi256_ps(some));
    if (const int oddLanes = _mm256_movemask_ps(odd)) {
        alignas(32) float a[8], l[8];
        _mm256_store_ps(a, alpha);
        _mm256_store_ps(l, length);
        for (int i = 0; i < 8; ++i)
            if (oddLanes & (1 << i))
                a[i] = segmentOpacity(a[i], l[i]);
        alpha = _mm256_load_ps(a);
    }
    if (c.shading)
        alpha = _mm256_mul_ps(alpha, h[4]);
    const __m256 shows = _mm256_and_ps(_mm256_cmp_ps(alpha, zero, _CMP_GT_OQ), _mm256_castsi256_ps(some));
    const __m256 weight = _mm256_mul_ps(_mm256_sub_ps(one, acc[3]), alpha);
    for (int ch = 0; ch < 3; ++ch)
        acc[ch] = _mm256_blendv_ps(acc[ch], _mm256_add_ps(acc[ch], _mm256_mul_ps(weight, h[ch + 1])), shows);
    acc[3] = _mm256_blendv_ps(acc[3], _mm256_add_ps(acc[3], weight), shows);
    visible = _mm256_or_ps(visible, shows);
}

// classifySample for the lanes of `lanes` into h (opacity, shaded colour,
// gradient-opacity factor); the other lanes keep theirs.
void classifyPending(const MarchContext& c, const Packet::Sample& at, __m256 value, __m256i lanes, __m256 h[5]) {
    const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f), keep = _mm256_castsi256_ps(lanes);
    __m256 e[4];
    classify(c, value, e[0], e[1], e[2], e[3]);
    __m256 factor = one;
    if (c.shading) {
        const __m256 lit = _mm256_and_ps(_mm256_cmp_ps(e[0], zero, _CMP_GT_OQ), keep);
        PackedShade shade;
        if (shadeVisible(c, lit, at.rows, at.cx, at.cy, at.cz, at.fx, at.fy, at.fz, shade)) {
            for (int ch = 1; ch < 4; ++ch)
                e[ch] = _mm256_blendv_ps(
                    e[ch], _mm256_min_ps(_mm256_add_ps(_mm256_mul_ps(e[ch], shade.diffuse), shade.specular), one), lit);
            factor = _mm256_blendv_ps(one, shade.opacity, lit);
        }
    }
    for (int ch = 0; ch < 4; ++ch)
        h[ch] = _mm256_blendv_ps(h[ch], e[ch], keep);
    h[4] = _mm256_blendv_ps(h[4], factor, keep);
}

// composite for one step, for the lanes of `lanes` (rays of one sample).
void compositeOne(const MarchContext& c, const Packet::Sample& at, __m256 value, __m256i lanes, __m256 acc[4],
                  __m256& visible) {
    const __m256 zero = _mm256_setzero_ps();
    __m256 alpha, red, green, blue;
    classify(c, value, alpha, red, green, blue);
    __m256 shows = _mm256_and_ps(_mm256_cmp_ps(alpha, zero, _CMP_GT_OQ), _mm256_castsi256_ps(lanes));
    if (c.shading) {
        shadeLanes(c, shows, at.rows, at.cx, at.cy, at.cz, at.fx, at.fy, at.fz, red, green, blue, alpha);
        shows = _mm256_and_ps(shows, _mm256_cmp_ps(alpha, zero, _CMP_GT_OQ));
    }
    const __m256 weight = _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(1.0f), acc[3]), alpha);
    acc[0] = _mm256_blendv_ps(acc[0], _mm256_add_ps(acc[0], _mm256_mul_ps(weight, red)), shows);
    acc[1] = _mm256_blendv_ps(acc[1], _mm256_add_ps(acc[1], _mm256_mul_ps(weight, green)), shows);
    acc[2] = _mm256_blendv_ps(acc[2], _mm256_add_ps(acc[2], _mm256_mul_ps(weight, blue)), shows);
    acc[3] = _mm256_blendv_ps(acc[3], _mm256_add_ps(acc[3], weight), shows);
    visible = _mm256_or_ps(visible, shows);
}

// refinedSegment for the lanes of `lanes` (sample k at `at`, its value
// `back`; the value of sample k - 1 `front`, and where that sample lies and
// its rows in `before` for the lanes of beforeLanes): out = opacity,
// premultiplied colour, shaded.
void refineSegments(const MarchContext& c, const Packet& p, const IndexRay rays[8], __m256i k, __m256i lanes,
                    const Packet::Sample& at, __m256 front, __m256 back, const Packet::Sample& before,
                    __m256i beforeLanes, __m256 out[4], MarchCounters& counters) {
    constexpr int Steps = PreintegrationTable::RefineSteps;
    const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f), opaque = _mm256_set1_ps(c.opaque);
    const __m256i oneI = _mm256_set1_epi32(1);
    const __m256 t0 = p.sampleT(_mm256_sub_epi32(k, oneI)), t1 = p.sampleT(k), span = _mm256_sub_ps(t1, t0);
    const __m256i face = _mm256_andnot_si256(
        _mm256_and_si256(_mm256_cmpgt_epi32(k, p.kBegin), _mm256_cmpgt_epi32(_mm256_add_epi32(p.kEnd, oneI), k)), lanes);
    for (int ch = 0; ch < 4; ++ch)
        out[ch] = zero;
    // Every sub-sample and table read first, for all lanes: they do not
    // depend on one another, and issued together their gathers and loads
    // overlap instead of waiting in turn. Lanes that stop early have read
    // a little for nothing.
    Packet::Sample sub[Steps - 1];
    __m256 value[Steps + 1], parts[Steps][4];
    value[0] = front;
    value[Steps] = back;
    for (int j = 1; j < Steps; ++j) {
        sub[j - 1] = p.locate(_mm256_add_ps(t0, _mm256_mul_ps(span, _mm256_set1_ps(float(j) * (1.0f / Steps)))));
        value[j] = p.valueSharing(sub[j - 1], lanes, c.shading != nullptr, at, lanes, before, beforeLanes);
    }
    for (int j = 0; j < Steps; ++j)
        segmentsAt(c, value[j], value[j + 1], parts[j]);
    __m256i going = lanes;
    for (int j = 1; j <= Steps; ++j) {
        if (j < Steps)
            counters.samples += laneCount(going);
        const Packet::Sample& q = j < Steps ? sub[j - 1] : at;
        __m256* e = parts[j - 1];
        faceLengths(rays, k, _mm256_and_si256(face, going), e);
        __m256 visible = _mm256_and_ps(_mm256_cmp_ps(e[0], zero, _CMP_GT_OQ), _mm256_castsi256_ps(going));
        PackedShade shade;
        if (c.shading && shadeVisible(c, visible, q.rows, q.cx, q.cy, q.cz, q.fx, q.fy, q.fz, shade)) {
            for (int ch = 1; ch < 4; ++ch)
                e[ch] = _mm256_mul_ps(_mm256_min_ps(_mm256_add_ps(_mm256_mul_ps(e[ch], shade.diffuse),
                                                                  _mm256_mul_ps(shade.specular, e[0])),
                                                    e[0]),
                                      shade.opacity);
            e[0] = _mm256_mul_ps(e[0], shade.opacity);
            visible = _mm256_and_ps(visible, _mm256_cmp_ps(e[0], zero, _CMP_GT_OQ));
        }
        const __m256 rest = _mm256_sub_ps(one, out[0]);
        for (int ch = 0; ch < 4; ++ch)
            out[ch] = _mm256_blendv_ps(out[ch], _mm256_add_ps(out[ch], _mm256_mul_ps(rest, e[ch])), visible);
        going = _mm256_andnot_si256(_mm256_castps_si256(_mm256_and_ps(visible, _mm256_cmp_ps(out[0], opaque, _CMP_GE_OQ))),
                                    going);
        if (_mm256_testz_si256(going, going))
            break;
    }
}

// Pre-integrated classification (marchScalar's marchSegments), lane by lane.
void marchSegments8(const MarchContext& c, const IndexRay rays[8], Rgba out[8], MarchCounters& counters) {
    const Packet p(c, rays);
    const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
    const __m256i oneI = _mm256_set1_epi32(1);
    const __m256 opaque = _mm256_set1_ps(c.opaque);
    const __m256i single = _mm256_cmpeq_epi32(p.kFirst, p.kLast); // a ray of one sample
    __m256i k = p.kFirst;
    __m256 acc[4] = {zero, zero, zero, zero}, previous = zero;
    __m256 pending[5] = {zero, zero, zero, zero, one}; // classifySample of sample k - 1
    __m256i done = _mm256_setzero_si256(), known = _mm256_setzero_si256(); // previous, pending hold sample k - 1
    __m256i owesBack = _mm256_setzero_si256(); // pending's half of the segment before it is still to composite
    Packet::DistanceMemo distances = Packet::noBlocksYet();
    Packet::Sample last{}; // sample k - 1 where known: the cell rows refinement may share
    for (;;) {
        const __m256i live = p.liveLanes(k, done);
        if (_mm256_testz_si256(live, live))
            break;
        const __m256i pastFirst = _mm256_and_si256(_mm256_cmpgt_epi32(k, p.kFirst), live);
        Packet::Sample at = p.locate(p.sampleT(k));
        __m256i next = _mm256_add_epi32(k, oneI), clear = _mm256_setzero_si256();
        if (c.distance)
            clear = p.clearJump(at, live, next, distances);
        // What the segment into k may span: the values known, else their blocks' ranges.
        const __m256i unknownFront = _mm256_andnot_si256(known, pastFirst);
        // A clear sample whose sample before lies in a clear block too adds
        // nothing, refined or not: a step spans at most adjacent blocks,
        // whose ranges overlap, so every value between the two is within a
        // bin of an invisible TF. Only one after a read sample is bounded.
        const __m256i clearBack = _mm256_and_si256(clear, _mm256_or_si256(_mm256_and_si256(pastFirst, known),
                                                                          _mm256_andnot_si256(p.adjacentSteps, pastFirst)));
        __m256 lo = previous, hi = previous;
        Packet::Sample prior{};
        const __m256i bounded = _mm256_andnot_si256(_mm256_and_si256(clear, p.adjacentSteps), unknownFront);
        if (!_mm256_testz_si256(bounded, bounded)) {
            prior = p.locate(p.sampleT(_mm256_sub_epi32(k, oneI)));
            p.blockRanges(prior, bounded, lo, hi);
        }
        __m256i read = _mm256_andnot_si256(clear, live);
        if (!_mm256_testz_si256(clearBack, clearBack)) {
            // A clear sample is read only when the segment into it may be refined.
            __m256 backLo = zero, backHi = zero;
            p.blockRanges(at, clearBack, backLo, backHi);
            read = _mm256_or_si256(read, refineFlags(c, _mm256_min_ps(lo, backLo), _mm256_max_ps(hi, backHi), clearBack));
        }
        const __m256i owed = _mm256_and_si256(known, pastFirst); // sample k - 1 is pending
        if (_mm256_testz_si256(read, read) && _mm256_testz_si256(owed, owed)) {
            k = next;
            counters.skips += laneCount(clear);
            known = _mm256_setzero_si256();
            continue;
        }
        p.prefetchAhead(k, read);
        const __m256 value = p.value(at, read, c.shading != nullptr);
        counters.samples += laneCount(read);
        __m256i refine = _mm256_setzero_si256(), fetch = _mm256_setzero_si256();
        const __m256i pair = _mm256_and_si256(pastFirst, read);
        if (!_mm256_testz_si256(pair, pair)) {
            const __m256i maybe = refineFlags(c, _mm256_min_ps(lo, value), _mm256_max_ps(hi, value), pair);
            fetch = _mm256_and_si256(maybe, unknownFront);
            if (!_mm256_testz_si256(fetch, fetch)) { // reached by a jump: the value one sample back
                previous = _mm256_blendv_ps(previous, p.value(prior, fetch, false), _mm256_castsi256_ps(fetch));
                counters.samples += laneCount(fetch);
            }
            // Lanes whose front was known have their exact flag in maybe already.
            refine = _mm256_andnot_si256(fetch, maybe);
            if (!_mm256_testz_si256(fetch, fetch))
                refine = _mm256_or_si256(
                    refine, refineFlags(c, _mm256_min_ps(previous, value), _mm256_max_ps(previous, value), fetch));
        }
        __m256 visible = _mm256_setzero_ps();
        const __m256i alone = _mm256_and_si256(single, read);
        if (!_mm256_testz_si256(alone, alone)) // a ray of one sample: its sample for one step
            compositeOne(c, at, value, alone, acc, visible);
        // Sample k - 1: its halves of the segments either side that are not refined.
        const __m256 segment = p.segmentLengths(k), half = _mm256_set1_ps(0.5f);
        const __m256i flush = _mm256_andnot_si256(single, _mm256_and_si256(pastFirst, known));
        if (!_mm256_testz_si256(flush, flush)) {
            const __m256 backPart = _mm256_and_ps(_mm256_castsi256_ps(owesBack),
                                                  _mm256_mul_ps(half, p.segmentLengths(_mm256_sub_epi32(k, oneI))));
            const __m256 forwardPart = _mm256_andnot_ps(_mm256_castsi256_ps(refine), _mm256_mul_ps(half, segment));
            compositeParts(c, flush, _mm256_add_ps(backPart, forwardPart), pending, acc, visible);
        }
        const __m256i stillOpen = _mm256_andnot_si256(
            _mm256_castps_si256(_mm256_and_ps(visible, _mm256_cmp_ps(acc[3], opaque, _CMP_GE_OQ))), refine);
        if (!_mm256_testz_si256(stillOpen, stillOpen)) {
            // Sample k - 1's rows: last step's, or the fetched ones (read
            // without the gradient's neighbours, so not shared when shading).
            __m256i beforeLanes = owed;
            Packet::Sample before = last;
            if (!c.shading && !_mm256_testz_si256(fetch, fetch)) {
                before.cx = _mm256_blendv_epi8(before.cx, prior.cx, fetch);
                before.cy = _mm256_blendv_epi8(before.cy, prior.cy, fetch);
                before.cz = _mm256_blendv_epi8(before.cz, prior.cz, fetch);
                for (int r = 0; r < 4; ++r)
                    before.rows.rows[r] = _mm256_blendv_epi8(before.rows.rows[r], prior.rows.rows[r], fetch);
                beforeLanes = _mm256_or_si256(beforeLanes, fetch);
            }
            __m256 parts[4];
            refineSegments(c, p, rays, k, stillOpen, at, previous, value, before, beforeLanes, parts, counters);
            const __m256 shows = _mm256_and_ps(_mm256_castsi256_ps(stillOpen), _mm256_cmp_ps(parts[0], zero, _CMP_GT_OQ));
            const __m256 rest = _mm256_sub_ps(one, acc[3]);
            for (int ch = 0; ch < 4; ++ch) {
                const __m256 x = ch == 3 ? parts[0] : parts[ch + 1];
                acc[ch] = _mm256_blendv_ps(acc[ch], _mm256_add_ps(acc[ch], _mm256_mul_ps(rest, x)), shows);
            }
            visible = _mm256_or_ps(visible, shows);
        }
        done = _mm256_or_si256(done, _mm256_castps_si256(_mm256_and_ps(_mm256_cmp_ps(acc[3], opaque, _CMP_GE_OQ), visible)));
        // Sample k, pending until the segment after it is known.
        const __m256i classified = _mm256_andnot_si256(_mm256_or_si256(single, done), read);
        if (!_mm256_testz_si256(classified, classified))
            classifyPending(c, at, value, classified, pending);
        owesBack = _mm256_andnot_si256(refine, pastFirst);
        previous = _mm256_blendv_ps(previous, value, _mm256_castsi256_ps(read));
        known = read;
        last = at;
        // Clear lanes jump now, unless they just stopped; one that jumped
        // past sample k + 1 no longer knows its previous value.
        const __m256i jumping = _mm256_andnot_si256(done, clear);
        counters.skips += laneCount(jumping);
        known = _mm256_andnot_si256(_mm256_and_si256(jumping, _mm256_cmpgt_epi32(next, _mm256_add_epi32(k, oneI))), known);
        k = next;
        // Lanes past their last sample: its half of the segment before it.
        const __m256i ending = _mm256_andnot_si256(
            done, _mm256_and_si256(_mm256_and_si256(known, owesBack), _mm256_cmpgt_epi32(k, p.kLast)));
        if (!_mm256_testz_si256(ending, ending)) {
            __m256 ended = _mm256_setzero_ps();
            compositeParts(c, ending, _mm256_mul_ps(half, p.segmentLengths(_mm256_sub_epi32(k, oneI))), pending, acc,
                           ended);
        }
    }
    store(acc, out);
}

} // namespace

void marchPacket8(const MarchContext& c, const IndexRay rays[8], Rgba out[8], MarchCounters& counters) {
    if (c.segments)
        marchSegments8(c, rays, out, counters);
    else
        marchSamples8(c, rays, out, counters);
}

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

} // namespace fovea
