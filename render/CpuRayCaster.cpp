#include "CpuRayCaster.h"

#include "RayJitter.h"

#include "ParallelRows.h"
#include "RayFootprint.h"
#include "RayMarch.h"
#include "march/Kernels.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace fovea {
namespace {

int bandRows(const RayCastSettings& settings, int rows) {
    if (settings.rowsPerBand > 0)
        return settings.rowsPerBand;
    const int threads = settings.threads > 0 ? settings.threads : idealRenderThreads();
    return std::clamp(rows / (4 * threads), 1, 32);
}

bool noVoxels(Dims d) { return d.x < 1 || d.y < 1 || d.z < 1; }

bool finite(Vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// The caster's own preconditions. The doors (scene checks, volume geometry
// checks) refuse such input first; this keeps a NaN that slipped past them
// from becoming a voxel index far outside the volume.
void checkInputs(const VolumeGeometry& volume, const Camera& camera, const RayCastSettings& settings, double dt) {
    const bool geometry = finite(volume.spacing) && finite(volume.origin) && finite(volume.direction.column(0)) &&
                          finite(volume.direction.column(1)) && finite(volume.direction.column(2));
    const bool view = finite(camera.position) && finite(camera.focalPoint) && finite(camera.viewUp) &&
                      std::isfinite(camera.viewAngle) && std::isfinite(camera.parallelScale);
    if (!geometry || !view || !(dt > 0) || !std::isfinite(dt) || !(settings.opacityUnitDistance > 0) ||
        !std::isfinite(settings.opacityUnitDistance))
        throw std::invalid_argument("the CPU pass was given a non-finite camera, geometry or step");
}

uint8_t toByte(float v) { return uint8_t(std::floor(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f)); }

// The pixel of grid x grid rays that all miss: the background added up as
// render() adds a ray (acc 0, rest 1), then averaged.
std::array<uint8_t, 4> missPixel(Rgb bg, int grid) {
    float sum[3] = {0, 0, 0};
    const float channel[3] = {float(bg.r), float(bg.g), float(bg.b)};
    for (int ray = 0; ray < grid * grid; ++ray)
        for (int k = 0; k < 3; ++k)
            sum[k] += 0.0f + 1.0f * channel[k];
    const float inv = 1.0f / float(grid * grid);
    return {toByte(sum[0] * inv), toByte(sum[1] * inv), toByte(sum[2] * inv), 255};
}

// The pixels (within `pixels`) whose rays can meet the box of these eight
// corners: the bounds of their projections, a pixel wider each way; all of
// `pixels` where a corner lies behind a perspective camera.
PixelRect screenBounds(const ViewRays& rays, const std::array<Vec3, 8>& corners, PixelRect pixels) {
    double lo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    double hi[2] = {-lo[0], -lo[1]};
    for (const Vec3& corner : corners) {
        const auto at = rays.project(corner);
        if (!at || !std::isfinite((*at)[0]) || !std::isfinite((*at)[1]))
            return pixels;
        for (int a = 0; a < 2; ++a) {
            lo[a] = std::min(lo[a], (*at)[size_t(a)]);
            hi[a] = std::max(hi[a], (*at)[size_t(a)]);
        }
    }
    auto clampTo = [](double v, int a, int b) { return int(std::clamp(v, double(a), double(b))); };
    const int xa = clampTo(std::floor(lo[0]) - 1, pixels.x, pixels.x + pixels.width);
    const int xb = clampTo(std::ceil(hi[0]) + 1, pixels.x, pixels.x + pixels.width);
    const int ya = clampTo(std::floor(lo[1]) - 1, pixels.y, pixels.y + pixels.height);
    const int yb = clampTo(std::ceil(hi[1]) + 1, pixels.y, pixels.y + pixels.height);
    return {xa, ya, std::max(xb - xa, 0), std::max(yb - ya, 0)};
}

// Where rays can meet the volume's box and the crop box (clip planes are
// not bounded; the rays they cut away still miss cheaply).
PixelRect keptFootprint(const ViewRays& rays, const VolumeGeometry& g, const Cuts& cuts, PixelRect pixels) {
    const Vec3 last{double(g.dims.x - 1) * g.spacing.x, double(g.dims.y - 1) * g.spacing.y,
                    double(g.dims.z - 1) * g.spacing.z};
    std::array<Vec3, 8> volume = boxCorners({}, last);
    for (Vec3& corner : volume)
        corner = g.origin + g.direction * corner;
    PixelRect r = screenBounds(rays, volume, pixels);
    if (cuts.crop)
        r = screenBounds(rays, boxCorners(cuts.crop->lo, cuts.crop->hi), r);
    return r;
}

} // namespace

// Everything a march reads besides the voxels, for one camera, TF and set
// of settings; it holds what the context points into, so it stays in place.
struct CpuRayCaster::MarchSetup {
    double dt;
    std::vector<ClassifiedPair> pairs;
    std::shared_ptr<const PreintegrationTable> segments;
    std::shared_ptr<const EmptySpaceMap> widened;
    MarchShading shading{};
    MarchContext context;

    MarchSetup(const VolumeGeometry& volume, const VoxelWindow& window, const MinMaxBlocks& blocks,
               const Camera& camera, const PreparedTransferFunction& tf, const RayCastSettings& settings)
        : dt(settings.sampleDistance / std::max(settings.stepFactor, 1)), context(marchGeometry(volume, window)) {
        checkInputs(volume, camera, settings, dt);
        MarchContext& c = context;
        c.dt = float(dt);
        c.storedMin = float(tf.table.storedMin());
        if (isProjection(settings.blend)) {
            setProjection(blocks, tf, settings);
            return;
        }
        const std::vector<ClassifiedSample> stepTable = tf.table.forStep(dt / settings.opacityUnitDistance);
        pairs = pairTable(stepTable);
        c.table = pairs.data();
        c.tableLast = int(stepTable.size()) - 1;
        if (settings.classification == Classification::Preintegrated) {
            segments = tf.preintegrated(dt / settings.opacityUnitDistance, settings.preintegrationBins,
                                        settings.refineThreshold);
            c.segments = segments->entries().data();
            c.refine = segments->refineFlags().data();
            c.refinePoints = segments->refinePoints();
            c.refineInverseBin = 1.0f / float(segments->refineBinWidth());
            c.flatRunCount = int(segments->flatRuns().size());
            for (int r = 0; r < c.flatRunCount; ++r) {
                c.flatFirst[r] = segments->flatRuns()[size_t(r)][0];
                c.flatLast[r] = segments->flatRuns()[size_t(r)][1];
            }
            c.segmentPoints = segments->gridPoints();
            c.segmentInverseBin = 1.0f / float(segments->binWidth());
            c.blockRanges = blocks.packedRanges();
            widened = tf.preintegratedSpace(settings.preintegrationBins);
        }
        const EmptySpaceMap& emptySpace = widened ? *widened : tf.emptySpace;
        c.distance = settings.emptySpaceSkipping ? emptySpace.distances() : nullptr;
        const Dims bd = emptySpace.blockDims();
        c.blockDims[0] = bd.x;
        c.blockDims[1] = bd.y;
        c.blockDims[2] = bd.z;
        c.blockCount = bd.x * bd.y * bd.z;
        c.opaque = float(1.0 - settings.earlyTerminationEpsilon);
        if (settings.shading.needsGradient()) {
            shading = marchShading(shadingFrame(settings.shading, camera, volume.direction, volume.spacing,
                                                double(blocks.storedMax()) - double(blocks.storedMin()),
                                                std::abs(volume.valueMap.scale)));
            c.shading = &shading;
        }
    }
    // A projection classifies one value per ray with the TF as it is (no
    // step correction, no shading) and skips by the blocks' value ranges.
    void setProjection(const MinMaxBlocks& blocks, const PreparedTransferFunction& tf,
                       const RayCastSettings& settings) {
        MarchContext& c = context;
        const std::vector<ClassifiedSample>& entries = tf.table.entries();
        pairs = pairTable(entries);
        c.table = pairs.data();
        c.tableLast = int(entries.size()) - 1;
        c.blend = settings.blend;
        c.projectionStop = float(tf.table.projectionStop(settings.blend));
        c.projectionFloor = float(tf.table.projectionStop(settings.blend == Blend::Mip ? Blend::MinIp : Blend::Mip));
        c.blockRanges = settings.emptySpaceSkipping ? blocks.packedRanges() : nullptr;
        if (c.blockRanges && settings.blend != Blend::Average) {
            // The map's reads pay only where it has clear blocks to jump (a
            // MinIP's flat top is mostly bone's few blocks: paper 30 -> 42 ms with it).
            widened = tf.projectionSpace(settings.blend);
            if (double(widened->visibleBlockCount()) < 0.9 * double(blocks.blockCount()))
                c.distance = widened->distances();
        }
        const Dims bd = blocks.blockDims();
        c.blockDims[0] = bd.x;
        c.blockDims[1] = bd.y;
        c.blockDims[2] = bd.z;
        c.blockCount = bd.x * bd.y * bd.z;
        c.opaque = float(1.0 - settings.earlyTerminationEpsilon);
    }
    MarchSetup(const MarchSetup&) = delete;
    MarchSetup& operator=(const MarchSetup&) = delete;
};

CpuRayCaster::CpuRayCaster(const Volume& volume, const MinMaxBlocks& blocks)
    : m_geometry(volume.geometry()), m_window(VoxelWindow::of(volume)), m_blocks(blocks) {}

CpuRayCaster::CpuRayCaster(const VolumeGeometry& geometry, VoxelWindow window, const MinMaxBlocks& blocks)
    : m_geometry(geometry), m_window(window), m_blocks(blocks) {}

void CpuRayCaster::checkWindow(const Camera& camera, int width, int height, PixelRect pixels) const {
    if (m_window.box == IndexBox::whole(m_geometry.dims))
        return;
    if (!m_window.box.contains(rayFootprint(camera, width, height, pixels, m_geometry)))
        throw std::invalid_argument("the CPU pass was asked for rays that read voxels outside its window");
}

RayCastStats CpuRayCaster::render(const Camera& camera, int width, int height, PixelRect pixels,
                                  const PreparedTransferFunction& tf,
                                  const RayCastSettings& settings, uint8_t* rgba,
                                  int64_t strideBytes, const std::atomic<bool>* cancel) const {
    RayCastStats stats;
    const int x0 = std::max(pixels.x, 0), y0 = std::max(pixels.y, 0);
    const int x1 = std::min(pixels.x + pixels.width, width);
    const int y1 = std::min(pixels.y + pixels.height, height);
    if (x1 <= x0 || y1 <= y0 || noVoxels(m_geometry.dims))
        return stats;
    checkWindow(camera, width, height, {x0, y0, x1 - x0, y1 - y0});

    const MarchSetup setup(m_geometry, m_window, m_blocks, camera, tf, settings);
    const MarchContext& c = setup.context;
    const double dt = setup.dt;
    const int grid = std::max(1, int(std::lround(std::sqrt(double(settings.raysPerPixel)))));

    const ViewRays rays(camera, width, height);
    const IndexTransform toIndex(m_geometry, settings.cuts);
    const Rgb bg = settings.background;
    // The widest kernel first, then narrower ones for the row's last rays:
    // after 16-lane packets, 8-lane ones (a CPU with AVX-512 has AVX2).
    const MarchKernel kernel = packetKernelFits(c) ? chosenKernel(settings.kernel) : MarchKernel::Scalar;
    stats.kernel = kernel;
    std::vector<MarchKernel> widths;
    for (MarchKernel k : {MarchKernel::Avx512, MarchKernel::Avx2})
        if (kernelLanes(k) <= kernelLanes(kernel) && cpuHasKernel(k))
            widths.push_back(k);
    std::atomic<int64_t> totalSamples{0}, totalSkips{0};
    // Rays outside the kept region's screen footprint miss it: their pixels
    // are the background, summed as a missing ray's are, byte for byte.
    const PixelRect all{x0, y0, x1 - x0, y1 - y0};
    const PixelRect cast = settings.footprintCulling ? keptFootprint(rays, m_geometry, settings.cuts, all) : all;
    const std::array<uint8_t, 4> miss = missPixel(bg, grid);
    runInterleavedRows(
        y1 - y0, settings.threads,
        [&](int row) {
            const int y = y0 + row;
            uint8_t* line = rgba + int64_t(y) * strideBytes;
            const bool rowCast = y >= cast.y && y < cast.y + cast.height;
            const int xa = rowCast ? cast.x : x1, xb = rowCast ? cast.x + cast.width : x1;
            for (int x = x0; x < x1; ++x)
                if (x < xa || x >= xb)
                    std::copy(miss.begin(), miss.end(), line + int64_t(x) * 4);
            if (xb <= xa)
                return;
            const int count = xb - xa;
            std::vector<float> sum(size_t(count) * 3, 0.0f);
            MarchCounters counters;
            for (int sy = 0; sy < grid; ++sy)
                for (int sx = 0; sx < grid; ++sx) {
                    const double fy = y + (sy + 0.5) / grid;
                    // Where ray i starts within its first step (RayJitter.h).
                    auto startSteps = [&](int i) {
                        return settings.rayJitter
                                   ? subRayJitter(uint32_t(xa + i), uint32_t(y), sy * grid + sx, grid * grid)
                                   : 0.0;
                    };
                    auto rayAt = [&](int i) {
                        return toIndexRay(toIndex, rays.through(xa + i + (sx + 0.5) / grid, fy), dt, startSteps(i));
                    };
                    auto add = [&](int i, const Rgba& acc) {
                        const float rest = 1.0f - acc.a;
                        float* px = &sum[size_t(i) * 3];
                        px[0] += acc.r + rest * float(bg.r);
                        px[1] += acc.g + rest * float(bg.g);
                        px[2] += acc.b + rest * float(bg.b);
                    };
                    int i = 0;
                    for (MarchKernel wide : widths) {
                        const int lanes = kernelLanes(wide);
                        for (; i + lanes <= count; i += lanes) {
                            IndexRay packet[16];
                            double starts[16];
                            for (int l = 0; l < lanes; ++l)
                                starts[l] = startSteps(i + l);
                            for (int h = 0; h < lanes; h += 8)
                                indexRays8(toIndex, rays, double(xa + i + h), (sx + 0.5) / grid, fy, dt, starts + h,
                                           packet + h);
                            bool fits = true;
                            for (int l = 0; l < lanes; ++l)
                                fits = fits && packet[l].kEnd < (int64_t(1) << 30) &&
                                       packet[l].kBegin > -(int64_t(1) << 30);
                            Rgba acc[16];
                            if (fits)
                                marchPacket(wide, c, packet, acc, counters);
                            else
                                for (int l = 0; l < lanes; ++l)
                                    acc[l] = marchScalar(c, packet[l], counters);
                            for (int l = 0; l < lanes; ++l)
                                add(i + l, acc[l]);
                        }
                    }
                    for (; i < count; ++i)
                        add(i, marchScalar(c, rayAt(i), counters));
                }
            const float inv = 1.0f / float(grid * grid);
            uint8_t* out = line + int64_t(xa) * 4;
            for (int i = 0; i < count; ++i, out += 4) {
                out[0] = toByte(sum[size_t(i) * 3] * inv);
                out[1] = toByte(sum[size_t(i) * 3 + 1] * inv);
                out[2] = toByte(sum[size_t(i) * 3 + 2] * inv);
                out[3] = 255;
            }
            totalSamples.fetch_add(counters.samples, std::memory_order_relaxed);
            totalSkips.fetch_add(counters.skips, std::memory_order_relaxed);
        },
        cancel, bandRows(settings, y1 - y0));
    stats.samples = totalSamples.load();
    stats.skips = totalSkips.load();
    stats.rays = int64_t(x1 - x0) * (y1 - y0) * grid * grid;
    stats.cancelled = cancel && cancel->load();
    return stats;
}

std::optional<PickedSample> CpuRayCaster::pick(const Camera& camera, int width, int height, double px, double py,
                                               const PreparedTransferFunction& tf, const RayCastSettings& settings,
                                               double opacity) const {
    if (noVoxels(m_geometry.dims) || width < 1 || height < 1 || !(opacity > 0.0 && opacity < 1.0))
        return std::nullopt;
    checkWindow(camera, width, height, {int(std::floor(px)), int(std::floor(py)), 1, 1});
    MarchSetup setup(m_geometry, m_window, m_blocks, camera, tf, settings);
    setup.context.opaque = float(opacity);
    const Ray ray = ViewRays(camera, width, height).through(px, py);
    const IndexRay indexRay = toIndexRay(IndexTransform(m_geometry, settings.cuts), ray, setup.dt);
    MarchCounters counters;
    marchScalar(setup.context, indexRay, counters);
    if (counters.stoppedAt < 0)
        return std::nullopt;
    const double t = double(sampleT(indexRay, counters.stoppedAt, float(setup.dt)));
    return PickedSample{t, ray.origin + t * ray.direction};
}

} // namespace fovea
