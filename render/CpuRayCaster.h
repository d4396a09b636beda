#pragma once

#include "Blend.h"
#include "Camera.h"
#include "ClassificationTable.h"
#include "Cuts.h"
#include "EmptySpaceMap.h"
#include "MarchKernel.h"
#include "PreparedTransferFunction.h"
#include "MinMaxBlocks.h"
#include "Shading.h"
#include "TransferFunction.h"
#include "Volume.h"
#include "VoxelWindow.h"

#include <atomic>
#include <cstdint>
#include <optional>

namespace fovea {

// A rectangle of view pixels, top-left origin.
struct PixelRect {
    int x = 0, y = 0, width = 0, height = 0;
    int64_t area() const { return int64_t(width) * height; }
    friend bool operator==(PixelRect, PixelRect) = default;
};

struct RayCastSettings {
    double sampleDistance = 1.0; // mm, before the step factor
    double opacityUnitDistance = 1.0;
    int raysPerPixel = 1;        // 1, 4, 16 or 64
    int stepFactor = 1;          // divides the sample distance
    double earlyTerminationEpsilon = 0.005;
    Rgb background;
    Shading shading; // of the TF this call classifies with (the lens may have its own)
    Classification classification = Classification::Post;
    // Composite, or a projection (MIP, MinIP, mean), which classifies one
    // value per ray and ignores shading and classification.
    Blend blend = Blend::Composite;
    // The crop box and clip planes: every ray's interval is cut to them.
    Cuts cuts;
    int preintegrationBins = PreintegrationTable::DefaultBins; // the bench measures others
    // Pre-integrated segments spanning a larger TF change are refined (1: none).
    float refineThreshold = PreintegrationTable::DefaultRefineThreshold;
    bool emptySpaceSkipping = true;
    // Each ray starts a hashed fraction of a step nearer the eye (RayJitter.h),
    // in the CPU and GL passes alike.
    bool rayJitter = false;
    // Pixels whose rays cannot meet the volume's box and the crop box (by
    // their corners' projections) are the background without a ray; off
    // marches every ray (the tests compare the two).
    bool footprintCulling = true;
    // None: FOVEA_KERNEL, else the fastest the CPU has (chosenKernel).
    std::optional<MarchKernel> kernel;
    int threads = 0;             // 0: one per core
    // Rows are interleaved over threads in bands of this many (1: the paper's
    // single rows). 0: bands of up to 32 rows, fastest on most scenes, but at
    // least 4 bands per thread so that a small ROI still spreads over all.
    int rowsPerBand = 0;
};

struct RayCastStats {
    int64_t samples = 0; // classified samples (not skipped)
    int64_t skips = 0;   // jumps over empty blocks
    int64_t rays = 0;
    bool cancelled = false;
    // The kernel that marched the rays: the one chosen, or scalar where the
    // packet kernel cannot address the volume (packetKernelFits).
    MarchKernel kernel = MarchKernel::Scalar;
};

// Where a pick ray met what the user sees: its parameter (mm from the
// camera ray's origin) and the patient-space point.
struct PickedSample {
    double t = 0;
    Vec3 point;
};

// Full-resolution CPU ray caster of DESIGN.md's optical model: samples at
// t_k = k * dt from the ray origin, trilinear in index space, one shared
// classification table, opacity correction, front-to-back compositing, early
// termination, exact empty-space skipping. Deterministic for any number of
// threads: each pixel is a pure function of the scene.
class CpuRayCaster {
  public:
    CpuRayCaster(const Volume& volume, const MinMaxBlocks& blocks);
    // A volume of which only `window` is in memory (out of core): render
    // and pick refuse, with std::invalid_argument, rays that would read
    // outside it (rayFootprint says which voxels a rectangle reads).
    CpuRayCaster(const VolumeGeometry& geometry, VoxelWindow window, const MinMaxBlocks& blocks);

    // Renders `pixels` of a width x height view into an RGBA8 buffer holding
    // the whole view (rows of `strideBytes`). Rows are interleaved over threads.
    RayCastStats render(const Camera& camera, int width, int height, PixelRect pixels,
                        const PreparedTransferFunction& tf, const RayCastSettings& settings,
                        uint8_t* rgba, int64_t strideBytes,
                        const std::atomic<bool>* cancel = nullptr) const;

    // The first sample of the ray through view point (px, py) (pixel
    // centres at + 0.5) at which the ray's accumulated opacity reaches
    // `opacity`: the marcher's own samples, classification and compositing,
    // with early termination at `opacity` instead of 1 - epsilon. None when
    // the ray never gets that opaque.
    std::optional<PickedSample> pick(const Camera& camera, int width, int height, double px, double py,
                                     const PreparedTransferFunction& tf, const RayCastSettings& settings,
                                     double opacity = 0.5) const;

  private:
    struct MarchSetup;
    void checkWindow(const Camera& camera, int width, int height, PixelRect pixels) const;
    VolumeGeometry m_geometry;
    VoxelWindow m_window;
    const MinMaxBlocks& m_blocks;
};

} // namespace fovea
