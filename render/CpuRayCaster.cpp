#include "CpuRayCaster.h"

#include "ParallelRows.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fovea {
namespace {

struct IndexRay {
    float o[3], d[3];
    int64_t kBegin, kEnd; // inclusive sample range; empty when kBegin > kEnd
};

// Ray in index space and the samples k * dt that fall inside [0, n-1]^3.
IndexRay toIndexRay(const Volume& volume, const Ray& ray, double dt) {
    const Vec3 o = volume.worldToIndex(ray.origin);
    const Vec3 dl = volume.direction.transposed() * ray.direction;
    const Vec3 d{dl.x / volume.spacing.x, dl.y / volume.spacing.y, dl.z / volume.spacing.z};
    double tEnter = 0.0, tExit = std::numeric_limits<double>::infinity();
    const Dims dims = volume.dims();
    for (int a = 0; a < 3; ++a) {
        const double hi = double(dims[a] - 1);
        if (d[a] == 0.0) {
            if (o[a] < 0.0 || o[a] > hi)
                tExit = -1.0;
            continue;
        }
        double t0 = (0.0 - o[a]) / d[a], t1 = (hi - o[a]) / d[a];
        if (t0 > t1)
            std::swap(t0, t1);
        tEnter = std::max(tEnter, t0);
        tExit = std::min(tExit, t1);
    }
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
    r.kBegin = int64_t(std::ceil(tEnter / dt));
    r.kEnd = int64_t(std::floor(tExit / dt));
    return r;
}

struct MarchContext {
    const int16_t* voxels;
    int64_t n[3];
    int64_t stride[3];    // voxel strides, 0 along a dimension of 1
    int64_t cellMax[3];   // largest cell index
    float upper[3];       // n - 1
    const ClassifiedSample* table;
    int tableLast;
    float storedMin;
    const uint8_t* distance; // null: no skipping
    int64_t blockDims[3];
    float dt;
    float opaque; // 1 - epsilon
};

struct Rgba {
    float r = 0, g = 0, b = 0, a = 0;
};

// First sample index past the empty box of blocks around a block at distance d.
int64_t skipEmptyBox(const MarchContext& c, const IndexRay& ray, const int64_t cell[3], int dist,
                     int64_t k) {
    constexpr float Margin = 0.01f; // cells; covers rounding of the sample positions
    float tExit = std::numeric_limits<float>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (ray.d[a] == 0.0f)
            continue;
        const int64_t block = cell[a] >> MinMaxBlocks::BlockShift;
        const float lo = float((block - dist + 1) * MinMaxBlocks::BlockCells) + Margin;
        const float hi = float((block + dist) * MinMaxBlocks::BlockCells) - Margin;
        const float bound = ray.d[a] > 0 ? hi : lo;
        tExit = std::min(tExit, (bound - ray.o[a]) / ray.d[a]);
    }
    const float kExit = std::floor(tExit / c.dt);
    return std::max(k + 1, kExit >= float(ray.kEnd) ? ray.kEnd + 1 : int64_t(kExit) + 1);
}

Rgba march(const MarchContext& c, const IndexRay& ray, int64_t& samples) {
    Rgba acc;
    for (int64_t k = ray.kBegin; k <= ray.kEnd;) {
        const float t = float(k) * c.dt;
        float p[3];
        int64_t cell[3];
        float f[3];
        for (int a = 0; a < 3; ++a) {
            p[a] = std::clamp(ray.o[a] + t * ray.d[a], 0.0f, c.upper[a]);
            cell[a] = std::min(int64_t(p[a]), c.cellMax[a]);
            f[a] = p[a] - float(cell[a]);
        }
        if (c.distance) {
            const int64_t block = (cell[0] >> MinMaxBlocks::BlockShift) +
                                  c.blockDims[0] * ((cell[1] >> MinMaxBlocks::BlockShift) +
                                                    c.blockDims[1] * (cell[2] >> MinMaxBlocks::BlockShift));
            const int dist = c.distance[block];
            if (dist > 0) {
                k = skipEmptyBox(c, ray, cell, dist, k);
                continue;
            }
        }
        const int16_t* v = c.voxels + cell[0] + c.n[0] * (cell[1] + c.n[1] * cell[2]);
        const int64_t sx = c.stride[0], sy = c.stride[1], sz = c.stride[2];
        const float c00 = float(v[0]) + f[0] * float(v[sx] - v[0]);
        const float c10 = float(v[sy]) + f[0] * float(v[sy + sx] - v[sy]);
        const float c01 = float(v[sz]) + f[0] * float(v[sz + sx] - v[sz]);
        const float c11 = float(v[sz + sy]) + f[0] * float(v[sz + sy + sx] - v[sz + sy]);
        const float c0 = c00 + f[1] * (c10 - c00);
        const float c1 = c01 + f[1] * (c11 - c01);
        const float value = c0 + f[2] * (c1 - c0);
        ++samples;

        const float u = std::max(value - c.storedMin, 0.0f);
        const int i = std::min(int(u), c.tableLast - 1);
        const float w = u - float(i);
        const ClassifiedSample& e0 = c.table[i];
        const ClassifiedSample& e1 = c.table[i + 1];
        const float alpha = e0.opacity + w * (e1.opacity - e0.opacity);
        if (alpha > 0.0f) {
            const float weight = (1.0f - acc.a) * alpha;
            acc.r += weight * (e0.r + w * (e1.r - e0.r));
            acc.g += weight * (e0.g + w * (e1.g - e0.g));
            acc.b += weight * (e0.b + w * (e1.b - e0.b));
            acc.a += weight;
            if (acc.a >= c.opaque)
                break;
        }
        ++k;
    }
    return acc;
}

uint8_t toByte(float v) { return uint8_t(std::floor(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f)); }

} // namespace

CpuRayCaster::CpuRayCaster(const Volume& volume, const MinMaxBlocks& blocks)
    : m_volume(volume), m_blocks(blocks) {}

RayCastStats CpuRayCaster::render(const Camera& camera, int width, int height, PixelRect pixels,
                                  const PreparedTransferFunction& tf,
                                  const RayCastSettings& settings, uint8_t* rgba,
                                  int64_t strideBytes, const std::atomic<bool>* cancel) const {
    RayCastStats stats;
    const int x0 = std::max(pixels.x, 0), y0 = std::max(pixels.y, 0);
    const int x1 = std::min(pixels.x + pixels.width, width);
    const int y1 = std::min(pixels.y + pixels.height, height);
    if (x1 <= x0 || y1 <= y0 || m_volume.isEmpty())
        return stats;

    const double dt = settings.sampleDistance / std::max(settings.stepFactor, 1);
    const std::vector<ClassifiedSample> stepTable =
        tf.table.forStep(dt / settings.opacityUnitDistance);
    const int grid = std::max(1, int(std::lround(std::sqrt(double(settings.raysPerPixel)))));

    MarchContext c{};
    c.voxels = m_volume.data();
    const Dims d = m_volume.dims();
    for (int a = 0; a < 3; ++a) {
        c.n[a] = d[a];
        c.cellMax[a] = std::max<int64_t>(d[a] - 2, 0);
        c.upper[a] = float(d[a] - 1);
    }
    c.stride[0] = d.x > 1 ? 1 : 0;
    c.stride[1] = d.y > 1 ? d.x : 0;
    c.stride[2] = d.z > 1 ? d.x * d.y : 0;
    c.table = stepTable.data();
    c.tableLast = int(stepTable.size()) - 1;
    c.storedMin = float(tf.table.storedMin());
    c.distance = settings.emptySpaceSkipping ? tf.emptySpace.distances() : nullptr;
    const Dims bd = tf.emptySpace.blockDims();
    c.blockDims[0] = bd.x;
    c.blockDims[1] = bd.y;
    c.blockDims[2] = bd.z;
    c.dt = float(dt);
    c.opaque = float(1.0 - settings.earlyTerminationEpsilon);

    const ViewRays rays(camera, width, height);
    const Rgb bg = settings.background;
    std::atomic<int64_t> totalSamples{0};
    runInterleavedRows(
        y1 - y0, settings.threads,
        [&](int row) {
            const int y = y0 + row;
            int64_t samples = 0;
            uint8_t* out = rgba + int64_t(y) * strideBytes + int64_t(x0) * 4;
            for (int x = x0; x < x1; ++x, out += 4) {
                float r = 0, g = 0, b = 0;
                for (int sy = 0; sy < grid; ++sy)
                    for (int sx = 0; sx < grid; ++sx) {
                        const Ray ray = rays.through(x + (sx + 0.5) / grid, y + (sy + 0.5) / grid);
                        const Rgba acc = march(c, toIndexRay(m_volume, ray, dt), samples);
                        const float rest = 1.0f - acc.a;
                        r += acc.r + rest * float(bg.r);
                        g += acc.g + rest * float(bg.g);
                        b += acc.b + rest * float(bg.b);
                    }
                const float inv = 1.0f / float(grid * grid);
                out[0] = toByte(r * inv);
                out[1] = toByte(g * inv);
                out[2] = toByte(b * inv);
                out[3] = 255;
            }
            totalSamples.fetch_add(samples, std::memory_order_relaxed);
        },
        cancel);
    stats.samples = totalSamples.load();
    stats.rays = int64_t(x1 - x0) * (y1 - y0) * grid * grid;
    stats.cancelled = cancel && cancel->load();
    return stats;
}

} // namespace fovea
