#pragma once

#include "Volume.h"

#include <atomic>
#include <cstdint>
#include <functional>

namespace fovea {

// The GPU's copy of the volume: downsampled by one factor s on all axes so
// that it fits the memory budget and the 3-D texture limit (DESIGN.md, "The
// hybrid frame"), spanning the same voxel-centre box.
struct ContextScale {
    double factor = 1.0; // s
    Dims dims;           // m = max(2, floor(n * s)) per axis (n where n < 2)
    Vec3 spacing;        // spacing * (n - 1) / (m - 1)
    int64_t bytes = 0;
};

// s = min(1, cbrt(budget / bytes), maxTexture3D / max(n)); where axes held at
// 2 samples would break the budget, s shrinks further for the others (DESIGN's
// formula alone does not guarantee it). Throws InputError when even the
// smallest grid exceeds the budget, or the texture limit is below 2.
ContextScale contextScale(const Volume& volume, int64_t budgetBytes, int maxTexture3D);

// The context volume whole, in RAM, from the streamed filter
// (ContextFilter.h): for tests and the bench, which compare its voxels; the
// context pass streams it to the GPU instead. A copy of the volume when
// s = 1. Empty when cancelled. `progress` gets the fraction done.
Volume makeContextVolume(const Volume& volume, const ContextScale& scale,
                         const std::atomic<bool>* cancel = nullptr,
                         const std::function<void(double)>& progress = {});

} // namespace fovea
