// The march on eight AVX2 lanes, and the rays of a packet set up four at a
// time in doubles exactly as toIndexRay sets them up one by one. AVX2 code
// generation (no FMA) only in this file.
#include "Camera.h"
#include "march/KernelTarget.h"
#include "march/Kernels.h"

FOVEA_KERNEL_TARGET_BEGIN("avx2")

#include "march/Avx2Lanes.h"
#include "march/SegmentMarch.h"

namespace fovea {

void kernels::marchAvx2(const MarchContext& c, const IndexRay* rays, Rgba* out,
                        MarchCounters& counters) {
    march::marchRays<lanes_avx2::Lanes>(c, rays, out, counters);
}

namespace {

struct Vec3x4 {
    __m256d x, y, z;
};

__m256d splat(double v) {
    return _mm256_set1_pd(v);
}

// toIndexRay's cutInterval lane by lane, and its steps from the cut interval
// in the same double operations, so a cut ray is the scalar one to the bit.
void cutLanes(const IndexCuts& cuts, const __m256d o[3], const __m256d d[3], double perStep, double* enter,
              double* exit, double* enterSteps, double* exitSteps, double* kb, double* ke) {
    alignas(32) double od[3][4], dd[3][4];
    for (int a = 0; a < 3; ++a) {
        _mm256_store_pd(od[a], o[a]);
        _mm256_store_pd(dd[a], d[a]);
    }
    for (int l = 0; l < 4; ++l) {
        const double ol[3] = {od[0][l], od[1][l], od[2][l]}, dl[3] = {dd[0][l], dd[1][l], dd[2][l]};
        cutInterval(cuts, ol, dl, enter[l], exit[l]);
        enterSteps[l] = enter[l] * perStep;
        exitSteps[l] = exit[l] * perStep;
        kb[l] = std::ceil(enterSteps[l]);
        ke[l] = std::floor(exitSteps[l]);
    }
}

// The operations of ViewRays::through and toIndexRay, four rays at a time.
void indexRays4(const IndexTransform& xf, const ViewRays& rays, __m256d px, double py, double dt, __m256d shift,
                IndexRay* out) {
    const Camera& cam = rays.camera();
    const Vec3 corner = rays.corner(), xs = rays.xStep(), ys = rays.yStep(), fw = rays.forward();
    const __m256d vpy = splat(py);
    // offset = (corner + px * xStep) - py * yStep
    const Vec3x4 offset{
        _mm256_sub_pd(_mm256_add_pd(splat(corner.x), _mm256_mul_pd(px, splat(xs.x))),
                      _mm256_mul_pd(vpy, splat(ys.x))),
        _mm256_sub_pd(_mm256_add_pd(splat(corner.y), _mm256_mul_pd(px, splat(xs.y))),
                      _mm256_mul_pd(vpy, splat(ys.y))),
        _mm256_sub_pd(_mm256_add_pd(splat(corner.z), _mm256_mul_pd(px, splat(xs.z))),
                      _mm256_mul_pd(vpy, splat(ys.z)))};
    Vec3x4 origin, dir;
    if (cam.parallel) {
        origin = {_mm256_add_pd(splat(cam.position.x), offset.x),
                  _mm256_add_pd(splat(cam.position.y), offset.y),
                  _mm256_add_pd(splat(cam.position.z), offset.z)};
        dir = {splat(fw.x), splat(fw.y), splat(fw.z)};
    } else {
        origin = {splat(cam.position.x), splat(cam.position.y), splat(cam.position.z)};
        const Vec3x4 a{_mm256_add_pd(splat(fw.x), offset.x), _mm256_add_pd(splat(fw.y), offset.y),
                       _mm256_add_pd(splat(fw.z), offset.z)};
        const __m256d n = _mm256_sqrt_pd(
            _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(a.x, a.x), _mm256_mul_pd(a.y, a.y)),
                          _mm256_mul_pd(a.z, a.z)));
        const __m256d inv = _mm256_div_pd(splat(1.0), n);
        const __m256d positive = _mm256_cmp_pd(n, _mm256_setzero_pd(), _CMP_GT_OQ);
        dir = {_mm256_blendv_pd(a.x, _mm256_mul_pd(inv, a.x), positive),
               _mm256_blendv_pd(a.y, _mm256_mul_pd(inv, a.y), positive),
               _mm256_blendv_pd(a.z, _mm256_mul_pd(inv, a.z), positive)};
    }
    const Vec3x4 rel{_mm256_sub_pd(origin.x, splat(xf.origin.x)),
                     _mm256_sub_pd(origin.y, splat(xf.origin.y)),
                     _mm256_sub_pd(origin.z, splat(xf.origin.z))};
    __m256d o[3], d[3];
    for (int r = 0; r < 3; ++r) {
        o[r] = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(splat(xf.m[r][0]), rel.x),
                                           _mm256_mul_pd(splat(xf.m[r][1]), rel.y)),
                             _mm256_mul_pd(splat(xf.m[r][2]), rel.z));
        d[r] = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(splat(xf.m[r][0]), dir.x),
                                           _mm256_mul_pd(splat(xf.m[r][1]), dir.y)),
                             _mm256_mul_pd(splat(xf.m[r][2]), dir.z));
        o[r] = _mm256_sub_pd(o[r], _mm256_mul_pd(shift, d[r]));
    }
    __m256d tEnter = _mm256_setzero_pd(), tExit = splat(__builtin_inf());
    const __m256d zero = _mm256_setzero_pd();
    for (int a = 0; a < 3; ++a) {
        const __m256d hi = splat(double(xf.dims[a] - 1));
        const __m256d still = _mm256_cmp_pd(d[a], zero, _CMP_EQ_OQ);
        const __m256d outside = _mm256_or_pd(_mm256_cmp_pd(o[a], zero, _CMP_LT_OQ),
                                             _mm256_cmp_pd(o[a], hi, _CMP_GT_OQ));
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
    const __m256d vEnterSteps = _mm256_mul_pd(tEnter, perStep),
                  vExitSteps = _mm256_mul_pd(tExit, perStep);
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
    if (xf.cuts.count > 0)
        cutLanes(xf.cuts, o, d, 1.0 / dt, enter, exit, enterSteps, exitSteps, kb, ke);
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

void indexRays8(const IndexTransform& transform, const ViewRays& rays, double x0, double subX,
                double y, double dt, const double* startSteps, IndexRay out[8]) {
    // px = x0 + i + subX, summed in this order like the scalar caller does.
    const __m256d base = _mm256_set1_pd(x0);
    const __m256d sub = _mm256_set1_pd(subX);
    // shift = startSteps * dt, as toIndexRay multiplies it
    const __m256d step = splat(dt);
    const __m256d shift0 = startSteps ? _mm256_mul_pd(_mm256_loadu_pd(startSteps), step) : _mm256_setzero_pd();
    const __m256d shift1 = startSteps ? _mm256_mul_pd(_mm256_loadu_pd(startSteps + 4), step) : _mm256_setzero_pd();
    indexRays4(transform, rays, _mm256_add_pd(_mm256_add_pd(base, _mm256_setr_pd(0, 1, 2, 3)), sub),
               y, dt, shift0, out);
    indexRays4(transform, rays, _mm256_add_pd(_mm256_add_pd(base, _mm256_setr_pd(4, 5, 6, 7)), sub),
               y, dt, shift1, out + 4);
}

} // namespace fovea

FOVEA_KERNEL_TARGET_END()
