#pragma once

#include "Vec3.h"

#include <algorithm>
#include <array>
#include <optional>
#include <utility>
#include <vector>

namespace fovea {

// A clip plane in patient millimetres (LPS): it keeps the points p with
// dot(normal, p - origin) >= 0, the side the normal points to (VTK's
// AddClippingPlane convention). The normal need not be unit length.
struct CutPlane {
    Vec3 origin;
    Vec3 normal;
    friend bool operator==(const CutPlane&, const CutPlane&) = default;
};

// An axis-aligned box in patient millimetres, [lo, hi] per axis: VTK's
// cropping region planes (xmin, xmax, ymin, ymax, zmin, zmax), keeping the
// box's inside (VTK's subvolume-only region flags).
struct CropBox {
    Vec3 lo, hi;
    friend bool operator==(const CropBox&, const CropBox&) = default;
};

// What of the volume a frame shows: its inside within the crop box and on
// the kept side of every clip plane. A ray's interval is cut to that (one
// convex region), so no sample is ever tested against a plane.
struct Cuts {
    static constexpr int MaxClipPlanes = 6;
    static constexpr int MaxPlanes = 6 + MaxClipPlanes;
    std::optional<CropBox> crop;
    std::vector<CutPlane> clipPlanes; // at most MaxClipPlanes
    bool empty() const { return !crop && clipPlanes.empty(); }
    // The crop box's six faces (x >= lo.x, x <= hi.x, ...), then the clip planes.
    std::vector<CutPlane> planes() const;
    friend bool operator==(const Cuts&, const Cuts&) = default;
};

// A box's corners (corner c takes hi along x where bit 0 of c is set, y
// bit 1, z bit 2) and its twelve edges as pairs of corners.
std::array<Vec3, 8> boxCorners(Vec3 lo, Vec3 hi);
std::array<std::pair<int, int>, 12> boxEdges();
// Where a plane cuts a box: the section's corners in order around it
// (none when the plane misses the box).
std::vector<Vec3> planeSection(const CutPlane& plane, const CropBox& box);

// A cut in a volume's index space: the kept points i have dot(a, i) >= b.
struct IndexHalfSpace {
    double a[3];
    double b;
};

// The cuts' half-spaces in the index space of a volume with this geometry
// (voxel (i, j, k) at origin + direction * (i sx, j sy, k sz)).
struct IndexCuts {
    std::array<IndexHalfSpace, Cuts::MaxPlanes> planes{};
    int count = 0;
};
IndexCuts indexCuts(const Cuts& cuts, Vec3 origin, const Mat3& direction, Vec3 spacing);

// Narrows [tEnter, tExit] of the index-space ray o + t d to the kept side of
// every half-space; an emptied interval ends up with tExit < tEnter. Every
// pass's ray setup calls this one function, so their intervals agree.
inline void cutInterval(const IndexCuts& cuts, const double o[3], const double d[3], double& tEnter,
                        double& tExit) {
    for (int p = 0; p < cuts.count; ++p) {
        const IndexHalfSpace& h = cuts.planes[size_t(p)];
        const double slope = h.a[0] * d[0] + h.a[1] * d[1] + h.a[2] * d[2];
        const double gap = h.b - (h.a[0] * o[0] + h.a[1] * o[1] + h.a[2] * o[2]);
        if (slope == 0.0) {
            if (gap > 0.0)
                tExit = -1.0;
        } else if (slope > 0.0) {
            tEnter = std::max(tEnter, gap / slope);
        } else {
            tExit = std::min(tExit, gap / slope);
        }
    }
}

} // namespace fovea
