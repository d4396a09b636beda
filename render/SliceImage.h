#pragma once

// The slice views' pictures: one index plane of the volume at a time, laid
// out on the screen in the radiological convention, through the W/L window.
// docs/DESIGN.md, "Slice views", says why index planes and not oblique ones.

#include "Blend.h"
#include "PatientOrientation.h"
#include "TransferFunction.h"
#include "Volume.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>

namespace fovea {

enum class SliceOrientation { Axial, Coronal, Sagittal };
inline constexpr SliceOrientation AllSliceOrientations[] = {
    SliceOrientation::Axial, SliceOrientation::Coronal, SliceOrientation::Sagittal};
// "axial", "coronal", "sagittal"
const char* sliceOrientationName(SliceOrientation orientation);

// Which index axes a slice view shows: `normal` across the slices (the one
// closest to the patient axis of the orientation), `right` and `down` along
// the screen's x and y, each running toward the patient direction the
// radiological convention puts there (axial: patient's left on the right,
// anterior at the top; coronal: left on the right, superior at the top;
// sagittal: posterior on the right, superior at the top), flipped where the
// index runs the other way.
struct SliceAxes {
    int normal = 2, right = 0, down = 1;
    bool rightFlipped = false, downFlipped = false;
};
SliceAxes sliceAxes(const Mat3& direction, SliceOrientation orientation);

// Patient-space unit vectors of the screen's +x and +y for these axes (for
// the edge letters: an oblique acquisition gets letters like "LA").
Vec3 screenRight(const VolumeGeometry& geometry, const SliceAxes& axes);
Vec3 screenDown(const VolumeGeometry& geometry, const SliceAxes& axes);
EdgeLetters edgeLetters(const VolumeGeometry& geometry, const SliceAxes& axes);

// Where a slice lies on the screen: square pixels of mmPerPixel, and the
// in-plane position, in mm from the first voxel centre along screen right
// and down, of the screen's top-left corner.
struct SliceViewport {
    double mmPerPixel = 1;
    double leftMm = 0, topMm = 0;
};
// The whole slice, centred, as large as fits width x height pixels.
SliceViewport fitSlice(const VolumeGeometry& geometry, const SliceAxes& axes, int width,
                       int height);

// A fitted viewport zoomed by `zoom` about the view's centre (width x
// height pixels) and moved by pan (mm along the screen's right and down).
struct SliceNavigation {
    static constexpr double MinZoom = 0.25, MaxZoom = 32;
    double zoom = 1;
    double panRightMm = 0, panDownMm = 0;
    friend bool operator==(const SliceNavigation&, const SliceNavigation&) = default;
};
SliceViewport navigate(const SliceViewport& fitted, int width, int height, const SliceNavigation& navigation);
// `navigation` zoomed by `factor` (clamped to MinZoom..MaxZoom) keeping the
// slice point under pixel (x, y) where it is.
SliceNavigation zoomedAbout(const SliceViewport& fitted, int width, int height, SliceNavigation navigation,
                            double factor, double x, double y);

// Continuous voxel index (ijk) under screen point (x, y) (pixel centres at
// + 0.5) on the slice at index coordinate `slice`, and back.
Vec3 sliceIndexAt(const VolumeGeometry& geometry, const SliceAxes& axes,
                  const SliceViewport& viewport, double slice, double x, double y);
std::array<double, 2> sliceScreenOf(const VolumeGeometry& geometry, const SliceAxes& axes,
                                    const SliceViewport& viewport, Vec3 ijk);

enum class SliceInterpolation { Nearest, Linear };

// A thick slice (slab): the planes within thicknessMm along the view's
// normal, centred on the slice (0: the slice alone), reduced per pixel to
// their maximum (Blend::Mip), minimum (MinIp) or mean (Average) before the
// window; Composite reads as Mip.
struct SliceSlab {
    double thicknessMm = 0;
    Blend mode = Blend::Mip;
    friend bool operator==(const SliceSlab&, const SliceSlab&) = default;
};
// A slab's running reduction with one more plane's stored value (the mean's
// sum is divided by the count at the end).
inline float slabReduce(Blend mode, float reduced, float value) {
    return mode == Blend::MinIp ? std::min(reduced, value) : mode == Blend::Average ? reduced + value
                                                                                      : std::max(reduced, value);
}

// The window's ramp: a stored value to grey 0..255.
struct GreyRamp {
    float a, b; // grey = stored * a + b, before clamping to 0..255
    GreyRamp(ValueMap map, WindowLevel window) {
        const double width = std::max(window.width, 1e-9);
        const double lo = window.level - width / 2;
        a = float(255.0 * map.scale / width);
        b = float(255.0 * (map.offset - lo) / width);
    }
    uint8_t operator()(float stored) const { return uint8_t(std::clamp(stored * a + b, 0.0f, 255.0f) + 0.5f); }
};

// How many planes a slab of `thicknessMm` spans: its thickness over the
// normal's spacing, rounded, 1 at least and the volume's planes at most.
int64_t slabPlanes(const VolumeGeometry& geometry, const SliceAxes& axes, double thicknessMm);

// Fills width x height pixels (rows of `stride` bytes) with black.
void fillBlack(uint8_t* grey, int64_t stride, int width, int height);

// Draws slice `slice` (0 .. dims[axes.normal] - 1) into `grey` (width x
// height, rows of `stride` bytes): data value through the window's ramp to
// 0..255, 0 outside the slice (a pixel is inside within half a voxel of a
// voxel centre). Linear interpolation is bilinear within the slice, clamped
// at its edges. A slice outside the volume draws black. A slab reduces its
// planes (those inside the volume) per pixel before the ramp.
void renderSlice(const Volume& volume, const SliceAxes& axes, int64_t slice,
                 const SliceViewport& viewport, WindowLevel window,
                 SliceInterpolation interpolation, uint8_t* grey, int64_t stride, int width,
                 int height, const SliceSlab& slab = {});

// A round length for a scale bar no longer than `maxMm` (1, 2 or 5 times a
// power of ten), and its label ("5 cm", "20 mm").
double scaleBarMm(double maxMm);
std::string scaleBarLabel(double mm);

} // namespace fovea
