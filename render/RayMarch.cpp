#include "RayMarch.h"

#include "Camera.h"
#include "EmptySpaceMap.h"
#include "MinMaxBlocks.h"
#include "Shading.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fovea {

std::vector<ClassifiedPair> pairTable(const std::vector<ClassifiedSample>& e) {
    std::vector<ClassifiedPair> pairs(e.size() > 1 ? e.size() - 1 : 0);
    for (size_t i = 0; i < pairs.size(); ++i)
        pairs[i] = {e[i].opacity, e[i + 1].opacity, e[i].r, e[i + 1].r,
                    e[i].g,       e[i + 1].g,       e[i].b, e[i + 1].b};
    return pairs;
}

MarchContext marchGeometry(const VolumeGeometry& geometry, const VoxelWindow& window) {
    MarchContext c{};
    c.voxels = window.data;
    const Dims d = geometry.dims;
    for (int a = 0; a < 3; ++a) {
        c.n[a] = d[a];
        c.cellMax[a] = std::max<int64_t>(d[a] - 2, 0);
        c.upper[a] = float(d[a] - 1);
        c.windowLo[a] = window.box.lo[a];
    }
    const int64_t wx = window.box.extent(0), wy = window.box.extent(1);
    c.stride[0] = d.x > 1 ? 1 : 0;
    c.stride[1] = d.y > 1 ? wx : 0;
    c.stride[2] = d.z > 1 ? wx * wy : 0;
    c.windowVoxels = window.box.voxelCount();
    return c;
}

IndexTransform::IndexTransform(const VolumeGeometry& volume, const Cuts& kept)
    : origin(volume.origin), dims(volume.dims), cuts(indexCuts(kept, volume.origin, volume.direction, volume.spacing)) {
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            m[r][c] = volume.direction.m[c][r] / volume.spacing[r];
}

IndexRay toIndexRay(const IndexTransform& x, const Ray& ray, double dt, double startSteps) {
    const Vec3 rel = ray.origin - x.origin;
    double o[3], d[3];
    const double shift = startSteps * dt;
    for (int r = 0; r < 3; ++r) {
        o[r] = x.m[r][0] * rel.x + x.m[r][1] * rel.y + x.m[r][2] * rel.z;
        d[r] = x.m[r][0] * ray.direction.x + x.m[r][1] * ray.direction.y + x.m[r][2] * ray.direction.z;
        o[r] = o[r] - shift * d[r];
    }
    double tEnter = 0.0, tExit = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        const double hi = double(x.dims[a] - 1);
        if (d[a] == 0.0) {
            if (o[a] < 0.0 || o[a] > hi)
                tExit = -1.0;
            continue;
        }
        const double inv = 1.0 / d[a];
        double t0 = (0.0 - o[a]) * inv, t1 = (hi - o[a]) * inv;
        if (t0 > t1)
            std::swap(t0, t1);
        tEnter = std::max(tEnter, t0);
        tExit = std::min(tExit, t1);
    }
    cutInterval(x.cuts, o, d, tEnter, tExit);
    IndexRay r{};
    for (int a = 0; a < 3; ++a) {
        r.o[a] = float(o[a]);
        r.d[a] = float(d[a]);
    }
    if (!(tExit >= tEnter)) {
        r.kBegin = 1;
        r.kEnd = 0;
        return r;
    }
    // A product, not a quotient: a sample a rounding error outside the box is
    // clamped onto its face, so either is safe, and this is faster.
    const double perStep = 1.0 / dt;
    r.kBegin = int64_t(std::ceil(tEnter * perStep));
    r.kEnd = int64_t(std::floor(tExit * perStep));
    setFaceLengths(r, tEnter * perStep, tExit * perStep, dt);
    return r;
}

void setFaceLengths(IndexRay& ray, double enterSteps, double exitSteps, double dt) {
    if (ray.kEnd <= ray.kBegin)
        return;
    const double enterGap = double(ray.kBegin) - enterSteps, exitGap = exitSteps - double(ray.kEnd);
    ray.firstLength = float(0.5 + 0.5 * enterGap);
    ray.lastLength = float(0.5 + 0.5 * exitGap);
    ray.enterLength = float(0.5 * enterGap);
    ray.exitLength = float(0.5 * exitGap);
    ray.enterT = float(enterSteps * dt);
    ray.exitT = float(exitSteps * dt);
}

float segmentOpacity(float alpha, float length) { return 1.0f - std::pow(1.0f - alpha, length); }

MarchShading marchShading(const ShadingFrame& f) {
    MarchShading m{};
    m.lit = f.lit;
    m.opacityByGradient = !f.gradientOpacity.empty();
    if (m.opacityByGradient) {
        // In stored units per mm, the kernel's magnitude: TF units / valueScale.
        const double top = f.gradientOpacity.back().first / f.valueScale;
        const double span = top > 0 ? top : 1.0;
        m.opacityScale = float(MarchShading::OpacitySteps / span);
        for (int i = 0; i <= MarchShading::OpacitySteps; ++i)
            m.opacity[size_t(i)] = float(gradientOpacityAt(
                f.gradientOpacity, span * double(i) / MarchShading::OpacitySteps * f.valueScale));
    }
    m.ambient = float(f.ambient);
    m.diffuse = float(f.diffuse);
    m.specular = float(f.specular);
    for (int a = 0; a < 3; ++a) {
        m.light[a] = float(f.light[a]);
        m.inverseSpacing[a] = float(f.inverseSpacing[a]);
    }
    m.inverseFlat = float(f.inverseFlat);
    m.wholePower = f.specularPower >= 1 && f.specularPower <= 128 && f.specularPower == std::floor(f.specularPower)
                       ? int(f.specularPower)
                       : 0;
    if (!m.wholePower)
        for (int i = 0; i <= MarchShading::PowerSteps; ++i)
            m.power[size_t(i)] = float(std::pow(double(i) / MarchShading::PowerSteps, f.specularPower));
    return m;
}

bool packetKernelFits(const MarchContext& c) {
    // 32-bit gather offsets and cell indices, and an x neighbour next to every voxel read.
    const int64_t cells = std::max({c.n[0], c.n[1], c.n[2]});
    return c.stride[0] == 1 && c.stride[1] > 0 && c.stride[2] > 0 && c.windowVoxels < (int64_t(1) << 31) - 1 &&
           cells < (int64_t(1) << 30) && c.tableLast < (1 << 27) && 8 * c.blockCount < (int64_t(1) << 31);
}

bool stepsStayAdjacent(const MarchContext& c, const IndexRay& ray) {
    const float step = float(MinMaxBlocks::BlockCells);
    return std::abs(ray.d[0]) * c.dt <= step && std::abs(ray.d[1]) * c.dt <= step && std::abs(ray.d[2]) * c.dt <= step;
}

float segmentLength(const IndexRay& ray, int64_t k) {
    if (k == ray.kBegin && ray.enterLength > 0.0f)
        return 2.0f * ray.enterLength;
    if (k > ray.kEnd)
        return 2.0f * ray.exitLength;
    return 1.0f;
}

} // namespace fovea
