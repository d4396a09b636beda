#pragma once

// The CPU pass's march: what it reads (MarchContext) and its entry points.
// The march itself is written once over lane types (render/march/), and
// every kernel performs the same float operations in the same order (no
// FMA contraction: the project builds in ISO mode and no kernel enables
// FMA), so a pixel is bitwise the same whichever kernel, ROI or thread
// computed it.

#include "Blend.h"
#include "ClassificationTable.h"
#include "Cuts.h"
#include "Preintegration.h"
#include "Shading.h"
#include "Volume.h"
#include "VoxelWindow.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace fovea {

struct Ray;

struct IndexRay {
    float o[3], d[3];
    int64_t kBegin, kEnd; // inclusive sample range; empty when kBegin > kEnd
    // A ray of two samples or more also samples the volume's faces where it
    // enters and leaves (at ray parameters enterT and exitT; sample indices
    // kBegin - 1 and kEnd + 1), and the gap between a face and the nearest
    // t_k is split between the two: the face sample stands for half of it
    // (enterLength, exitLength: 0 to 0.5 steps; 0 for no face sample) and
    // the first or last t_k for the other half plus half a step inwards
    // (firstLength, lastLength: 0.5 to 1). Without the face samples, dense
    // tissue cut by a face was missed by rays whose first t_k fell just
    // behind it. A ray of one sample keeps one whole step, so a one-slice
    // volume still shows.
    float firstLength = 1, lastLength = 1;
    float enterT = 0, exitT = 0, enterLength = 0, exitLength = 0;
};

// Opacity of a sample that stands for `length` steps instead of one. Where
// structures are cut by the volume's faces, samples only at t_k would miss
// or over-weight up to a step of the cut: the silhouettes of paper's scene
// at 1440x760 carried most of the error.
float segmentOpacity(float alpha, float length);

// The samples of a ray are firstSample(ray)..lastSample(ray), face samples included.
inline int64_t firstSample(const IndexRay& ray) { return ray.kBegin - (ray.enterLength > 0.0f ? 1 : 0); }
inline int64_t lastSample(const IndexRay& ray) { return ray.kEnd + (ray.exitLength > 0.0f ? 1 : 0); }

// Where sample k lies on the ray: t_k = k dt, or a face.
inline float sampleT(const IndexRay& ray, int64_t k, float dt) {
    return k < ray.kBegin ? ray.enterT : (k > ray.kEnd ? ray.exitT : float(k) * dt);
}

// The opacity of `length` steps of a sample whose step opacity is `alpha`:
// half a step exactly by a square root (what refined pre-integration's
// neighbours take), others by segmentOpacity.
inline float partOpacity(float alpha, float length) {
    if (length == 1.0f)
        return alpha;
    return length == 0.5f ? 1.0f - std::sqrt(1.0f - alpha) : segmentOpacity(alpha, length);
}
// How many steps sample k of `ray` stands for (post-classified).
inline float sampleLength(const IndexRay& ray, int64_t k) {
    if (k <= ray.kBegin)
        return k < ray.kBegin ? ray.enterLength : ray.firstLength;
    if (k >= ray.kEnd)
        return k > ray.kEnd ? ray.exitLength : ray.lastLength;
    return 1.0f;
}
// The opacity of sample k of `ray`, whose step opacity is `alpha`.
inline float sampleOpacity(const IndexRay& ray, int64_t k, float alpha) {
    const float length = sampleLength(ray, k);
    return length == 1.0f ? alpha : segmentOpacity(alpha, length);
}

// World-to-index map of a volume, computed once per frame.
// The cuts narrow every ray's interval inside the box (Cuts.h).
struct IndexTransform {
    double m[3][3]; // D^T scaled by 1 / spacing
    Vec3 origin;
    Dims dims;
    IndexCuts cuts;
    explicit IndexTransform(const Volume& volume, const Cuts& kept = {}) : IndexTransform(volume.geometry(), kept) {}
    explicit IndexTransform(const VolumeGeometry& geometry, const Cuts& kept = {});
};

// The ray in index space and the samples t_k = k * dt inside [0, n-1]^3
// and the cuts. `startSteps` (0 to 1, RayJitter.h) moves the ray's origin
// that many steps back along it, so its samples lie that far nearer the eye.
IndexRay toIndexRay(const IndexTransform& transform, const Ray& ray, double dt, double startSteps = 0.0);
// The face samples and lengths of a ray entering and leaving the volume at
// these ray parameters, in steps of dt.
void setFaceLengths(IndexRay& ray, double enterSteps, double exitSteps, double dt);

// Classification of the cell [i, i+1] of the stored-value table: both ends
// of every channel side by side, so one 32-byte load per ray has all a
// sample needs.
struct alignas(32) ClassifiedPair {
    float a0, a1, r0, r1, g0, g1, b0, b1;
};
std::vector<ClassifiedPair> pairTable(const std::vector<ClassifiedSample>& entries);

// ShadingFrame in the kernels' floats (RayMarch.cpp's shadeSample). A whole
// specular power (VTK's default 10, every preset's) is raised by repeated
// squaring: four multiplies for 10, closer to pow() than the table and no
// memory read per sample. Any other power is tabulated: read with linear
// interpolation it is within 1.2e-4 of pow() for powers up to 128 (h^2/8
// max f'').
struct MarchShading {
    static constexpr int PowerSteps = 4096;
    // Gradient opacity over magnitudes 0..its last point's, in this many
    // steps (the points fall between table entries: within a step's linear
    // error of the reference's exact function).
    static constexpr int OpacitySteps = 1024;
    bool lit;               // false: only gradient opacity
    bool opacityByGradient; // the table below is in use
    float opacityScale;     // table steps per stored unit per mm
    std::array<float, OpacitySteps + 1> opacity;
    float ambient, diffuse, specular;
    float light[3], inverseSpacing[3];
    float inverseFlat;
    int wholePower; // the specular power when it is a whole number, else 0 (the table)
    std::array<float, PowerSteps + 1> power; // (i / PowerSteps)^specularPower
};
// x^n by squaring, from n's highest bit down (n >= 1): the multiplies the
// packet kernel repeats lane by lane, in the same order.
inline float raiseWhole(float x, int n) {
    int bit = 31 - __builtin_clz(unsigned(n));
    float r = x;
    while (--bit >= 0) {
        r *= r;
        if (n & (1 << bit))
            r *= x;
    }
    return r;
}
MarchShading marchShading(const ShadingFrame& frame);

struct MarchContext {
    // The voxels of a window (VoxelWindow) of the volume: voxel (x, y, z)
    // is voxels[(x - windowLo[0]) * stride[0] + (y - windowLo[1]) * stride[1]
    // + (z - windowLo[2]) * stride[2]]; the whole volume for an in-memory one.
    const int16_t* voxels;
    int64_t windowLo[3];
    int64_t windowVoxels; // the window's voxel count
    int64_t n[3];       // the volume's dimensions
    int64_t stride[3];  // the window's voxel strides, 0 along a volume dimension of 1
    int64_t cellMax[3]; // largest cell index
    float upper[3];     // n - 1
    const ClassifiedPair* table; // tableLast entries
    int tableLast;               // index of the last stored-value entry
    float storedMin;
    const uint8_t* distance; // octant-major distances (EmptySpaceMap); null: no skipping
    int64_t blockDims[3];
    int64_t blockCount;
    float dt;
    float opaque; // 1 - epsilon
    const MarchShading* shading; // null: unshaded
    // Pre-integrated classification (null: post-classified samples): the
    // sub-segment table, its grid points per axis, 1 / its bin width, and
    // per grid cell whether a segment read there is refined.
    const ClassifiedSample* segments; // PreintegrationTable::entries
    int segmentPoints;
    float segmentInverseBin;
    const uint8_t* refine;
    int refinePoints; // the flags' grid (PreintegrationTable::refinePoints)
    float refineInverseBin;
    // PreintegrationTable::flatRuns: flatRunCount of them, first and last bins.
    int flatRunCount;
    int32_t flatFirst[PreintegrationTable::MaxFlatRuns], flatLast[PreintegrationTable::MaxFlatRuns];
    // Per block min | max << 16 (MinMaxBlocks): the bounds of the values a
    // clear sample would have, for deciding refinement without reading it,
    // and for skipping blocks that cannot change a projection (null: no
    // projection skipping).
    const int32_t* blockRanges;
    // Composite, or the projection the rays make (render/march/ProjectionMarch.h):
    // `table` then holds the TF uncorrected for the step, and a MIP ray stops
    // once its maximum reaches projectionStop (a MinIP ray once its minimum
    // falls to it), past which the table is flat.
    Blend blend;
    float projectionStop;
    // Where the table is flat from the other end (a MIP: up to this value,
    // the table's first entry; a MinIP: from it, its last): a block within
    // it cannot change the pixel whatever the ray's extreme, so it is
    // skipped as if the extreme were there already.
    float projectionFloor;
};

// The volume's part of a MarchContext: voxels, sizes, strides, bounds.
MarchContext marchGeometry(const VolumeGeometry& geometry, const VoxelWindow& window);
inline MarchContext marchGeometry(const Volume& volume) {
    return marchGeometry(volume.geometry(), VoxelWindow::of(volume));
}
// Index of voxel (x, y, z) in c.voxels.
inline int64_t windowIndex(const MarchContext& c, int64_t x, int64_t y, int64_t z) {
    return (x - c.windowLo[0]) * c.stride[0] + (y - c.windowLo[1]) * c.stride[1] + (z - c.windowLo[2]) * c.stride[2];
}

struct Rgba {
    float r = 0, g = 0, b = 0, a = 0;
};

struct MarchCounters {
    int64_t samples = 0, skips = 0;
    // The sample at which marchScalar's ray reached c.opaque (-1: it did
    // not), which picking reads with c.opaque set to its threshold.
    int64_t stoppedAt = -1;
};

// One ray (render/march/KernelScalar.cpp): the march on one lane, for
// every ray a wide kernel cannot address, and for picking (stoppedAt).
Rgba marchScalar(const MarchContext& c, const IndexRay& ray, MarchCounters& counters);

// Pre-integrated marching (c.segments set; docs/DESIGN.md, "Pre-integrated
// classification"): the segment from sample k - 1 to sample k is
// composited at k. Where the TF changes across it by more than the
// threshold (refinesSegment) it is refined (march/SegmentMarch.h). Elsewhere each
// sample is post-classified and composited once the segments either side
// of it are known, for its halves of those not refined (its whole step
// when neither is). A segment's length in steps: 1, or the gap to a face
// for the segments from and to the face samples. A ray of one sample
// composites its sample for one step. A sample in a clear block, or the
// value one sample back after a jump, is read only when the segment may be
// refined with the values its blocks allow, so skipping changes no byte
// (DESIGN.md names the one case it does not cover).
float segmentLength(const IndexRay& ray, int64_t k);
// Whether two consecutive samples of `ray` always lie in the same or
// adjacent empty-space blocks (a step moves at most a block along every
// axis): then a segment between two samples in clear blocks adds nothing.
bool stepsStayAdjacent(const MarchContext& c, const IndexRay& ray);
// Whether a segment whose values lie in front .. back (either order) may be
// refined; for the segment's own two values, whether it is.
inline bool refinesSegment(const MarchContext& c, float front, float back) {
    return c.refine[segmentCell(c.refinePoints, c.refineInverseBin, c.storedMin, front, back)] != 0;
}
// The segment from sample k - 1 (value front) to sample k (value back) of
// `length` steps is refined: split into RefineSteps equal sub-segments at
// the trilinear field's values, each read from c.segments at that length
// and shaded with its back end's gradient, composited front to back
// (stopping once opaque): render/march/SegmentMarch.h.

// What shading does to the sample at `cell` + `f`: colour = min(tf_colour *
// diffuseFactor + specular, 1), opacity *= opacityFactor. The gradient is
// the difference of the trilinear field one voxel either side (one-sided at
// the faces), in stored units per mm. The packet kernel shades all its lanes
// eight at once with the same float operations in the same order (the
// interior and the face forms chosen lane by lane), so both kernels shade
// bit for bit alike.
struct SampleShade {
    float diffuseFactor, specular, opacityFactor;
};
SampleShade shadeSample(const MarchContext& c, const int64_t cell[3], const float f[3]);
// The gradient shadeSample uses, in stored units per index step: along each
// axis the difference of the trilinear field one voxel either side, clamped
// into the volume and divided by the distance spanned. Along an axis where
// the cell has a voxel below it and two above it is computed from the
// voxels' central differences (the same value, in fewer reads); next to a
// face along that axis, from the two trilinear values.
void shadingGradient(const MarchContext& c, const int64_t cell[3], const float f[3], float g[3]);

// The rays through pixel centres (x0 + i + subX, y) for i in 0..7, exactly as
// toIndexRay(transform, rays.through(...), dt, startSteps[i]) gives them one
// by one (startSteps null: none).
void indexRays8(const IndexTransform& transform, const class ViewRays& rays, double x0, double subX,
                double y, double dt, const double* startSteps, IndexRay out[8]);

// Whether the wide kernels (render/march/Kernels.h) can march in c: 32-bit
// gather offsets reach every voxel, and x neighbours lie side by side.
bool packetKernelFits(const MarchContext& c);

} // namespace fovea
