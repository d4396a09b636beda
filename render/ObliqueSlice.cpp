#include "ObliqueSlice.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace fovea {
namespace {

constexpr double Degrees = 180.0 / 3.14159265358979323846;

Vec3 indexNormal(const VolumeGeometry& g, const SliceAxes& axes) {
    return g.direction.column(axes.normal);
}

// A unit vector perpendicular to `normal`: `preferred` with its part along
// the normal taken away, or `fallback`'s where `preferred` runs (nearly)
// along the normal.
Vec3 perpendicular(Vec3 preferred, Vec3 fallback, Vec3 normal) {
    const Vec3 p = preferred - dot(preferred, normal) * normal;
    if (norm(p) > 0.1)
        return normalized(p);
    return normalized(fallback - dot(fallback, normal) * normal);
}

// Index coordinates of patient points: ijk = toIndex * (p - origin), with
// the spacing folded in (the direction is orthonormal, as Volume assumes).
struct IndexMap {
    Mat3 toIndex;
    Vec3 origin;
    explicit IndexMap(const VolumeGeometry& g) : origin(g.origin) {
        const Mat3 t = g.direction.transposed();
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                toIndex.m[r][c] = t.m[r][c] / g.spacing[r];
    }
    Vec3 point(Vec3 p) const { return toIndex * (p - origin); }
    Vec3 vector(Vec3 v) const { return toIndex * v; }
};

// One screen row of a plane in index space: pixel x at start + x * step.
struct PixelGridRow {
    Vec3 start, step;
    Vec3 at(int x) const { return start + double(x) * step; }
};

// Where each pixel centre of one plane lies in index space: the first
// pixel's coordinates and the steps one pixel right and one down.
struct PixelGrid {
    Vec3 first, right, down;
    PixelGridRow row(int y) const { return {first + double(y) * down, right}; }
};

// One index axis of the voxels: its size and stride.
struct Axis {
    int64_t n = 1, stride = 1;
    bool inside(double c) const { return c >= -0.5 && c < double(n) - 0.5; }
};

// The volume's int16 voxels read at continuous index coordinates.
class VoxelReader {
  public:
    explicit VoxelReader(const Volume& v) : m_data(v.data()) {
        const Dims d = v.dims();
        m_axes[0] = {d.x, 1};
        m_axes[1] = {d.y, d.x};
        m_axes[2] = {d.z, d.x * d.y};
    }
    bool inside(Vec3 c) const {
        return m_axes[0].inside(c.x) && m_axes[1].inside(c.y) && m_axes[2].inside(c.z);
    }
    // Inside only: c + 0.5 lies in [0, n), so truncation is the rounding
    // (std::lround's, half away from zero, as renderSlice's) and needs no clamp.
    float nearest(Vec3 c) const {
        const int64_t offset = int64_t(c.x + 0.5) * m_axes[0].stride +
                               int64_t(c.y + 0.5) * m_axes[1].stride +
                               int64_t(c.z + 0.5) * m_axes[2].stride;
        return float(m_data[offset]);
    }
    // The pixels x0 .. x1 - 1 of a row whose points are inside: an interval,
    // as every coordinate moves monotonically along the row. Found from the
    // crossing points and settled by the per-pixel test, so that it is that
    // test's set exactly.
    std::pair<int, int> insideSpan(const PixelGridRow& row, int width) const {
        return span(row, 0, width, -0.5, 0.5, [this](Vec3 c) { return inside(c); });
    }
    // The pixels of [x0, x1) whose points lie in [0, n - 1) on every axis,
    // where trilinear needs no clamp (an interval too).
    std::pair<int, int> interiorSpan(const PixelGridRow& row, int x0, int x1) const {
        return span(row, x0, x1, 0.0, 1.0, [this](Vec3 c) { return interior(c); });
    }
    bool interior(Vec3 c) const {
        for (int a = 0; a < 3; ++a)
            if (!(c[a] >= 0 && c[a] < double(m_axes[a].n - 1)))
                return false;
        return true;
    }
    // trilinear() where interior(c): the same value, without the clamps.
    float trilinearInterior(Vec3 c) const {
        const int64_t i = int64_t(c.x), j = int64_t(c.y), k = int64_t(c.z);
        const float fx = float(c.x - double(i)), fy = float(c.y - double(j)),
                    fz = float(c.z - double(k));
        const int64_t sy = m_axes[1].stride, sz = m_axes[2].stride;
        const int16_t* p = m_data + i + j * sy + k * sz;
        auto lerp = [](float a, float b, float t) { return a + t * (b - a); };
        auto row = [&](const int16_t* q) { return lerp(float(q[0]), float(q[1]), fx); };
        auto plane = [&](const int16_t* q) { return lerp(row(q), row(q + sy), fy); };
        return lerp(plane(p), plane(p + sz), fz);
    }

  private:
    // The pixels of [x0, x1) where `test` holds, for a test that is a box
    // [low, n - high) on every axis.
    template <class Test>
    std::pair<int, int> span(const PixelGridRow& row, int x0, int x1, double low, double high,
                             Test test) const;

  public:
    // Clamped at the edges, as renderSlice's bilinear taps are.
    float trilinear(Vec3 c) const {
        int64_t offset = 0, step[3];
        float f[3];
        for (int a = 0; a < 3; ++a) {
            const Axis& axis = m_axes[a];
            const double i = std::clamp(c[a], 0.0, double(axis.n - 1));
            const int64_t i0 = std::min(int64_t(i), std::max<int64_t>(axis.n - 2, 0));
            offset += i0 * axis.stride;
            step[a] = axis.n > 1 ? axis.stride : 0;
            f[a] = float(i - double(i0));
        }
        const int16_t* p = m_data + offset;
        auto lerp = [](float a, float b, float t) { return a + t * (b - a); };
        auto row = [&](const int16_t* q) { return lerp(float(q[0]), float(q[step[0]]), f[0]); };
        auto plane = [&](const int16_t* q) { return lerp(row(q), row(q + step[1]), f[1]); };
        return lerp(plane(p), plane(p + step[2]), f[2]);
    }

  private:
    const int16_t* m_data;
    Axis m_axes[3];
};

template <class Test>
std::pair<int, int> VoxelReader::span(const PixelGridRow& row, int x0, int x1, double low,
                                      double high, Test test) const {
    double lo = x0, hi = x1;
    for (int a = 0; a < 3; ++a) {
        const double c0 = row.start[a], d = row.step[a], top = double(m_axes[a].n) - high;
        if (d == 0) {
            if (!(c0 >= low && c0 < top))
                return {x0, x0};
            continue;
        }
        const double t0 = (low - c0) / d, t1 = (top - c0) / d;
        lo = std::max(lo, std::min(t0, t1));
        hi = std::min(hi, std::max(t0, t1));
    }
    if (!(hi > lo - 2)) // NaN, or nothing in the box
        return {x0, x0};
    // The crossings to the nearest pixel, then settled by the test itself.
    int first = std::clamp(int(std::ceil(lo)), x0, x1),
        last = std::clamp(int(std::ceil(hi)), first, x1);
    while (first > x0 && test(row.at(first - 1)))
        --first;
    while (first < last && !test(row.at(first)))
        ++first;
    while (last < x1 && test(row.at(last)))
        ++last;
    while (last > first && !test(row.at(last - 1)))
        --last;
    return {first, last};
}

PixelGrid pixelGrid(const IndexMap& map, const SlicePlane& plane, double depth,
                    const SliceViewport& viewport) {
    const double half = 0.5 * viewport.mmPerPixel;
    const Vec3 corner = planePoint(plane, {viewport.leftMm + half, viewport.topMm + half, depth});
    return {map.point(corner), map.vector(viewport.mmPerPixel * plane.right),
            map.vector(viewport.mmPerPixel * plane.down)};
}

} // namespace

PlaneCoordinates planeCoordinates(const SlicePlane& plane, Vec3 point) {
    const Vec3 d = point - plane.origin;
    return {dot(d, plane.right), dot(d, plane.down), dot(d, plane.normal)};
}

Vec3 planePoint(const SlicePlane& plane, PlaneCoordinates at) {
    return plane.origin + at.u * plane.right + at.v * plane.down + at.depth * plane.normal;
}

EdgeLetters planeEdgeLetters(const SlicePlane& plane) {
    return {patientDirection(-plane.right), patientDirection(plane.right),
            patientDirection(-plane.down), patientDirection(plane.down)};
}

SlicePlane indexPlane(const VolumeGeometry& geometry, const SliceAxes& axes) {
    Vec3 corner; // the voxel centre at the slice's top-left, on slice 0
    corner[axes.right] = axes.rightFlipped ? double(geometry.dims[axes.right] - 1) : 0.0;
    corner[axes.down] = axes.downFlipped ? double(geometry.dims[axes.down] - 1) : 0.0;
    const Vec3 mm{corner.x * geometry.spacing.x, corner.y * geometry.spacing.y,
                  corner.z * geometry.spacing.z};
    return {screenRight(geometry, axes), screenDown(geometry, axes), indexNormal(geometry, axes),
            geometry.origin + geometry.direction * mm};
}

SlicePlane tiltedPlane(const VolumeGeometry& geometry, const SliceAxes& axes, const Mat3& tilt,
                       const SlicePlane& before, Vec3 pivot) {
    const SlicePlane untilted = indexPlane(geometry, axes);
    if (isUntilted(tilt))
        return untilted;
    SlicePlane plane;
    plane.normal = normalized(tilt * untilted.normal);
    plane.down = perpendicular(untilted.down, untilted.right, plane.normal);
    if (1 - dot(plane.normal, untilted.normal) < 1e-12 &&
        1 - dot(plane.down, untilted.down) < 1e-12)
        return untilted;
    const double handedness =
        dot(cross(untilted.right, untilted.down), untilted.normal) < 0 ? -1.0 : 1.0;
    plane.right = handedness * cross(plane.down, plane.normal);
    const PlaneCoordinates held = planeCoordinates(before, pivot);
    plane.origin = pivot - held.u * plane.right - held.v * plane.down;
    return plane;
}

bool isUntilted(const Mat3& tilt) {
    return tilt == Mat3{};
}

double tiltDegrees(const VolumeGeometry& geometry, const SliceAxes& axes, const SlicePlane& plane) {
    const double c = std::abs(dot(indexNormal(geometry, axes), plane.normal));
    return std::acos(std::clamp(c, 0.0, 1.0)) * Degrees;
}

double obliqueStepMm(const VolumeGeometry& geometry) {
    const double s = std::min({geometry.spacing.x, geometry.spacing.y, geometry.spacing.z});
    return s > 0 && std::isfinite(s) ? s : 1.0;
}

int64_t obliqueSlabPlanes(const VolumeGeometry& geometry, double thicknessMm) {
    if (!(thicknessMm > 0) || !std::isfinite(thicknessMm))
        return 1;
    const double planes = std::round(thicknessMm / obliqueStepMm(geometry));
    return std::clamp<int64_t>(int64_t(std::min(planes, 1e9)), 1, 4096);
}

void renderObliqueSlice(const Volume& volume, const SlicePlane& plane, double depth,
                        const SliceViewport& viewport, WindowLevel window,
                        SliceInterpolation interpolation, uint8_t* grey, int64_t stride, int width,
                        int height, const SliceSlab& slab) {
    if (width < 1 || height < 1)
        return;
    fillBlack(grey, stride, width, height);
    if (volume.isEmpty() || !(viewport.mmPerPixel > 0) || !std::isfinite(depth))
        return;
    const VolumeGeometry g = volume.geometry();
    const IndexMap map(g);
    const VoxelReader voxels(volume);
    const GreyRamp ramp(g.valueMap, window);
    const int64_t planes = obliqueSlabPlanes(g, slab.thicknessMm);
    const double step = obliqueStepMm(g);
    std::vector<float> reduced(static_cast<size_t>(width));
    std::vector<int> count(static_cast<size_t>(width));
    std::vector<PixelGrid> grids;
    for (int64_t k = 0; k < planes; ++k)
        grids.push_back(
            pixelGrid(map, plane, depth + (double(k) - 0.5 * double(planes - 1)) * step, viewport));
    const bool linear = interpolation == SliceInterpolation::Linear;
    for (int y = 0; y < height; ++y) {
        std::fill(count.begin(), count.end(), 0);
        for (const PixelGrid& grid : grids) {
            const PixelGridRow row = grid.row(y);
            const auto [x0, x1] = voxels.insideSpan(row, width);
            const auto [i0, i1] = linear ? voxels.interiorSpan(row, x0, x1) : std::pair{x1, x1};
            auto put = [&](int x, float v) {
                reduced[size_t(x)] =
                    count[size_t(x)]++ == 0 ? v : slabReduce(slab.mode, reduced[size_t(x)], v);
            };
            for (int x = x0; x < i0; ++x)
                put(x, linear ? voxels.trilinear(row.at(x)) : voxels.nearest(row.at(x)));
            for (int x = i0; x < i1; ++x)
                put(x, voxels.trilinearInterior(row.at(x)));
            for (int x = i1; x < x1; ++x)
                put(x, voxels.trilinear(row.at(x)));
        }
        uint8_t* out = grey + int64_t(y) * stride;
        for (int x = 0; x < width; ++x) {
            const int n = count[size_t(x)];
            if (n > 0)
                out[x] = ramp(slab.mode == Blend::Average && n > 1 ? reduced[size_t(x)] / float(n)
                                                                   : reduced[size_t(x)]);
        }
    }
}

} // namespace fovea
