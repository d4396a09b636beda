#include "SliceImage.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace fovea {
namespace {

struct Convention {
    int patientNormal;
    Vec3 right, down; // patient directions toward the screen's right and bottom
};

Convention conventionOf(SliceOrientation orientation) {
    switch (orientation) {
    case SliceOrientation::Axial:
        return {2, {1, 0, 0}, {0, 1, 0}};
    case SliceOrientation::Coronal:
        return {1, {1, 0, 0}, {0, 0, -1}};
    case SliceOrientation::Sagittal:
        break;
    }
    return {0, {0, 1, 0}, {0, 0, -1}};
}

double spacingOf(const VolumeGeometry& g, int axis) {
    return g.spacing[axis];
}

// Index coordinate along `axis` of the in-plane position `mm` (from the
// voxel centre at the screen's left or top edge of the slice).
double indexOfMm(const VolumeGeometry& g, int axis, bool flipped, double mm) {
    const double i = mm / spacingOf(g, axis);
    return flipped ? double(g.dims[axis] - 1) - i : i;
}

double mmOfIndex(const VolumeGeometry& g, int axis, bool flipped, double index) {
    return (flipped ? double(g.dims[axis] - 1) - index : index) * spacingOf(g, axis);
}

// Per screen column (or row): the continuous index of the pixel centre.
std::vector<double> pixelIndices(const VolumeGeometry& g, int axis, bool flipped, double startMm,
                                 double mmPerPixel, int count) {
    std::vector<double> out(size_t(std::max(count, 0)));
    for (int x = 0; x < count; ++x)
        out[size_t(x)] = indexOfMm(g, axis, flipped, startMm + (x + 0.5) * mmPerPixel);
    return out;
}

bool insideAxis(double index, int64_t n) {
    return index >= -0.5 && index < double(n) - 0.5;
}

int64_t strideOf(Dims d, int axis) {
    return axis == 0 ? 1 : (axis == 1 ? d.x : d.x * d.y);
}

struct LinearTap {
    int64_t offset = -1, next = 0; // first voxel's offset (-1: outside), step to the second
    float f = 0;
};

// Per screen column (or row): where its value is read along its axis.
// Nearest: the voxel's offset with f = 0 and no second voxel; linear: the
// first voxel and the step to the second (clamped at the edges).
std::vector<LinearTap> taps(const std::vector<double>& indices, int64_t n, int64_t axisStride,
                            SliceInterpolation interpolation) {
    std::vector<LinearTap> out(indices.size());
    for (size_t x = 0; x < indices.size(); ++x) {
        if (!insideAxis(indices[x], n))
            continue;
        if (interpolation == SliceInterpolation::Nearest) {
            out[x] = {int64_t(std::lround(indices[x])) * axisStride, 0, 0.0f};
            continue;
        }
        const double i = std::clamp(indices[x], 0.0, double(n - 1));
        const int64_t i0 = std::min(int64_t(i), std::max<int64_t>(n - 2, 0));
        out[x] = {i0 * axisStride, n > 1 ? axisStride : 0, float(i - double(i0))};
    }
    return out;
}

// One screen row of one plane: its stored values at the pixels inside it.
void sampleRow(const int16_t* plane, LinearTap row, const std::vector<LinearTap>& across,
               SliceInterpolation interpolation, float* values) {
    const int16_t* top = plane + row.offset;
    if (interpolation == SliceInterpolation::Nearest) {
        for (size_t x = 0; x < across.size(); ++x)
            if (across[x].offset >= 0)
                values[x] = float(top[across[x].offset]);
        return;
    }
    const int16_t* bottom = top + row.next;
    for (size_t x = 0; x < across.size(); ++x) {
        const LinearTap c = across[x];
        if (c.offset < 0)
            continue;
        const float t = float(top[c.offset]) + c.f * float(top[c.offset + c.next] - top[c.offset]);
        const float b = float(bottom[c.offset]) + c.f * float(bottom[c.offset + c.next] - bottom[c.offset]);
        values[x] = t + row.f * (b - t);
    }
}

// The slab's planes, first and last, inside the volume.
std::pair<int64_t, int64_t> slabRange(const VolumeGeometry& g, const SliceAxes& axes, int64_t slice,
                                      const SliceSlab& slab) {
    const int64_t planes = slabPlanes(g, axes, slab.thicknessMm);
    const int64_t first = slice - (planes - 1) / 2;
    return {std::max<int64_t>(first, 0), std::min(first + planes - 1, g.dims[axes.normal] - 1)};
}

// Each row: the slab's planes sampled and reduced (max, min or mean of the
// stored values), then through the ramp; a thin slice is a slab of one.
void renderPlanes(const Volume& v, const SliceAxes& axes, int64_t slice, const SliceSlab& slab,
                  const std::vector<double>& columns, const std::vector<double>& rows,
                  SliceInterpolation interpolation, GreyRamp ramp, uint8_t* grey, int64_t stride) {
    const Dims d = v.dims();
    const std::vector<LinearTap> across = taps(columns, d[axes.right], strideOf(d, axes.right), interpolation);
    const std::vector<LinearTap> downwards = taps(rows, d[axes.down], strideOf(d, axes.down), interpolation);
    const auto [first, last] = slabRange(v.geometry(), axes, slice, slab);
    const float count = float(last - first + 1);
    std::vector<float> value(columns.size()), reduced(columns.size());
    for (size_t y = 0; y < rows.size(); ++y) {
        uint8_t* out = grey + int64_t(y) * stride;
        const LinearTap row = downwards[y];
        if (row.offset < 0) {
            std::fill(out, out + columns.size(), uint8_t(0));
            continue;
        }
        for (int64_t p = first; p <= last; ++p) {
            const int16_t* plane = v.data() + p * strideOf(d, axes.normal);
            sampleRow(plane, row, across, interpolation, p == first ? reduced.data() : value.data());
            if (p == first)
                continue;
            for (size_t x = 0; x < columns.size(); ++x)
                reduced[x] = slabReduce(slab.mode, reduced[x], value[x]);
        }
        for (size_t x = 0; x < columns.size(); ++x)
            out[x] = across[x].offset < 0 ? 0
                                          : ramp(slab.mode == Blend::Average && count > 1 ? reduced[x] / count
                                                                                          : reduced[x]);
    }
}

} // namespace

const char* sliceOrientationName(SliceOrientation orientation) {
    switch (orientation) {
    case SliceOrientation::Axial:
        return "axial";
    case SliceOrientation::Coronal:
        return "coronal";
    case SliceOrientation::Sagittal:
        break;
    }
    return "sagittal";
}

SliceAxes sliceAxes(const Mat3& direction, SliceOrientation orientation) {
    const Convention want = conventionOf(orientation);
    SliceAxes axes;
    double best = -1;
    for (int a = 0; a < 3; ++a) {
        const double along = std::abs(direction.column(a)[want.patientNormal]);
        if (along > best) {
            best = along;
            axes.normal = a;
        }
    }
    const int p = axes.normal == 0 ? 1 : 0, q = axes.normal == 2 ? 1 : 2;
    const bool pRight = std::abs(dot(direction.column(p), want.right)) >=
                        std::abs(dot(direction.column(q), want.right));
    axes.right = pRight ? p : q;
    axes.down = pRight ? q : p;
    axes.rightFlipped = dot(direction.column(axes.right), want.right) < 0;
    axes.downFlipped = dot(direction.column(axes.down), want.down) < 0;
    return axes;
}

Vec3 screenRight(const VolumeGeometry& geometry, const SliceAxes& axes) {
    const Vec3 c = geometry.direction.column(axes.right);
    return axes.rightFlipped ? -c : c;
}

Vec3 screenDown(const VolumeGeometry& geometry, const SliceAxes& axes) {
    const Vec3 c = geometry.direction.column(axes.down);
    return axes.downFlipped ? -c : c;
}

EdgeLetters edgeLetters(const VolumeGeometry& geometry, const SliceAxes& axes) {
    const Vec3 right = screenRight(geometry, axes), down = screenDown(geometry, axes);
    return {patientDirection(-right), patientDirection(right), patientDirection(-down),
            patientDirection(down)};
}

SliceViewport fitSlice(const VolumeGeometry& geometry, const SliceAxes& axes, int width,
                       int height) {
    const double wideMm = double(geometry.dims[axes.right]) * spacingOf(geometry, axes.right);
    const double tallMm = double(geometry.dims[axes.down]) * spacingOf(geometry, axes.down);
    SliceViewport vp;
    vp.mmPerPixel = std::max(wideMm / std::max(width, 1), tallMm / std::max(height, 1));
    vp.leftMm = -0.5 * spacingOf(geometry, axes.right) - 0.5 * (width * vp.mmPerPixel - wideMm);
    vp.topMm = -0.5 * spacingOf(geometry, axes.down) - 0.5 * (height * vp.mmPerPixel - tallMm);
    return vp;
}

SliceViewport navigate(const SliceViewport& fitted, int width, int height, const SliceNavigation& n) {
    SliceViewport vp;
    vp.mmPerPixel = fitted.mmPerPixel / n.zoom;
    // The fitted view's centre stays at the centre, then the pan moves it;
    // unzoomed and unpanned, the fitted viewport to the bit.
    const double shrink = fitted.mmPerPixel - vp.mmPerPixel;
    vp.leftMm = fitted.leftMm + 0.5 * width * shrink + n.panRightMm;
    vp.topMm = fitted.topMm + 0.5 * height * shrink + n.panDownMm;
    return vp;
}

SliceNavigation zoomedAbout(const SliceViewport& fitted, int width, int height, SliceNavigation n, double factor,
                            double x, double y) {
    const SliceViewport before = navigate(fitted, width, height, n);
    n.zoom = std::clamp(n.zoom * factor, SliceNavigation::MinZoom, SliceNavigation::MaxZoom);
    const SliceViewport after = navigate(fitted, width, height, n);
    n.panRightMm += (before.leftMm + x * before.mmPerPixel) - (after.leftMm + x * after.mmPerPixel);
    n.panDownMm += (before.topMm + y * before.mmPerPixel) - (after.topMm + y * after.mmPerPixel);
    return n;
}

Vec3 sliceIndexAt(const VolumeGeometry& geometry, const SliceAxes& axes,
                  const SliceViewport& viewport, double slice, double x, double y) {
    Vec3 ijk;
    ijk[axes.normal] = slice;
    ijk[axes.right] = indexOfMm(geometry, axes.right, axes.rightFlipped,
                                viewport.leftMm + x * viewport.mmPerPixel);
    ijk[axes.down] =
        indexOfMm(geometry, axes.down, axes.downFlipped, viewport.topMm + y * viewport.mmPerPixel);
    return ijk;
}

std::array<double, 2> sliceScreenOf(const VolumeGeometry& geometry, const SliceAxes& axes,
                                    const SliceViewport& viewport, Vec3 ijk) {
    const double u = mmOfIndex(geometry, axes.right, axes.rightFlipped, ijk[axes.right]);
    const double v = mmOfIndex(geometry, axes.down, axes.downFlipped, ijk[axes.down]);
    return {(u - viewport.leftMm) / viewport.mmPerPixel,
            (v - viewport.topMm) / viewport.mmPerPixel};
}

void fillBlack(uint8_t* grey, int64_t stride, int width, int height) {
    for (int y = 0; y < height; ++y)
        std::fill(grey + int64_t(y) * stride, grey + int64_t(y) * stride + width, uint8_t(0));
}

void renderSlice(const Volume& volume, const SliceAxes& axes, int64_t slice,
                 const SliceViewport& viewport, WindowLevel window,
                 SliceInterpolation interpolation, uint8_t* grey, int64_t stride, int width,
                 int height, const SliceSlab& slab) {
    if (width < 1 || height < 1)
        return;
    const VolumeGeometry g = volume.geometry();
    if (volume.isEmpty() || slice < 0 || slice >= g.dims[axes.normal] ||
        !(viewport.mmPerPixel > 0)) {
        fillBlack(grey, stride, width, height);
        return;
    }
    const std::vector<double> columns =
        pixelIndices(g, axes.right, axes.rightFlipped, viewport.leftMm, viewport.mmPerPixel, width);
    const std::vector<double> rows =
        pixelIndices(g, axes.down, axes.downFlipped, viewport.topMm, viewport.mmPerPixel, height);
    renderPlanes(volume, axes, slice, slab, columns, rows, interpolation, GreyRamp(g.valueMap, window), grey, stride);
}

int64_t slabPlanes(const VolumeGeometry& geometry, const SliceAxes& axes, double thicknessMm) {
    const double spacing = spacingOf(geometry, axes.normal);
    if (!(thicknessMm > 0) || !std::isfinite(thicknessMm) || !(spacing > 0))
        return 1;
    const double planes = std::round(thicknessMm / spacing);
    return std::clamp<int64_t>(int64_t(std::min(planes, 1e9)), 1, std::max<int64_t>(geometry.dims[axes.normal], 1));
}

double scaleBarMm(double maxMm) {
    if (!(maxMm > 0) || !std::isfinite(maxMm))
        return 0;
    const double decade = std::pow(10.0, std::floor(std::log10(maxMm)));
    for (double m : {5.0, 2.0, 1.0})
        if (m * decade <= maxMm)
            return m * decade;
    return decade;
}

std::string scaleBarLabel(double mm) {
    auto number = [](double v) {
        char text[32];
        std::snprintf(text, sizeof text, "%g", v);
        return std::string(text);
    };
    if (mm >= 10 && std::fmod(mm, 10.0) == 0)
        return number(mm / 10) + " cm";
    return number(mm) + " mm";
}

} // namespace fovea
