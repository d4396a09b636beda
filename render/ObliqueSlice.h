#pragma once

// Oblique multiplanar reformatting: the slice views' planes turned off the
// acquisition axes together (they stay at right angles), each resampled at
// its screen's pixel grid from the full-resolution volume. docs/DESIGN.md,
// "Oblique planes", says how a plane is framed and sampled.

#include "SliceImage.h"

namespace fovea {

// A slice view's plane in patient space: unit vectors along the screen's
// right and down and the normal, and the point in-plane millimetres are
// measured from (a SliceViewport's leftMm and topMm count from it).
struct SlicePlane {
    Vec3 right{1, 0, 0}, down{0, 1, 0}, normal{0, 0, 1};
    Vec3 origin;
    friend bool operator==(const SlicePlane&, const SlicePlane&) = default;
};

// In-plane mm of a patient point (u along right, v along down) and its
// depth along the normal, and back.
struct PlaneCoordinates {
    double u = 0, v = 0, depth = 0;
};
PlaneCoordinates planeCoordinates(const SlicePlane& plane, Vec3 point);
Vec3 planePoint(const SlicePlane& plane, PlaneCoordinates at);

// The patient directions at the plane's screen edges (an oblique plane gets
// letters like "LA"); an untilted plane's are edgeLetters(geometry, axes).
EdgeLetters planeEdgeLetters(const SlicePlane& plane);

// The untilted plane of `axes`: renderSlice's screen axes, the normal along
// the index axis, and the voxel centre at the slice's top-left corner as the
// origin, so that a viewport means the same millimetres to both.
SlicePlane indexPlane(const VolumeGeometry& geometry, const SliceAxes& axes);

// The plane of `axes` turned by `tilt` (a rotation in patient space shared
// by the three views). Its normal is tilt times the index plane's; its down
// is the index plane's made perpendicular to the normal (the patient's head
// stays up as far as the tilt allows; the index plane's right where down
// runs along the normal); its right completes the index plane's handedness.
// The origin moves so that `pivot` keeps the in-plane mm it has on `before`
// (the picture turns about the crosshair, not about a corner). A turn that
// leaves the normal and down where they were (one about this plane's own
// normal, from another view's handle) gives the index plane itself.
SlicePlane tiltedPlane(const VolumeGeometry& geometry, const SliceAxes& axes, const Mat3& tilt,
                       const SlicePlane& before, Vec3 pivot);

// Whether `tilt` leaves the planes alone (to the bit): the index planes are
// then drawn by renderSlice's gather.
bool isUntilted(const Mat3& tilt);

// The angle (degrees) between a plane's normal and its index plane's.
double tiltDegrees(const VolumeGeometry& geometry, const SliceAxes& axes, const SlicePlane& plane);

// The distance between an oblique plane and the next when paging, and
// between an oblique slab's planes: the volume's finest spacing.
double obliqueStepMm(const VolumeGeometry& geometry);
// How many planes an oblique slab of `thicknessMm` samples: its thickness
// over obliqueStepMm, rounded, one at least (at most 4096).
int64_t obliqueSlabPlanes(const VolumeGeometry& geometry, double thicknessMm);

// Draws the plane at `depth` (mm along the normal from the origin) into
// `grey` (width x height, rows of `stride` bytes) through the window: each
// pixel centre's patient point read from the volume with trilinear
// interpolation (Linear) or from the nearest voxel, clamped at the volume's
// edges; black where the point is more than half a voxel past the outer
// voxel centres along any index axis (renderSlice's inside). A slab reduces
// obliqueSlabPlanes planes along the normal, centred on `depth`, over those
// of its samples that lie inside, before the ramp.
void renderObliqueSlice(const Volume& volume, const SlicePlane& plane, double depth,
                        const SliceViewport& viewport, WindowLevel window,
                        SliceInterpolation interpolation, uint8_t* grey, int64_t stride, int width,
                        int height, const SliceSlab& slab = {});

} // namespace fovea
