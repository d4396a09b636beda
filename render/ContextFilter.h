#pragma once

#include "Volume.h"

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

namespace fovea {

struct ContextScale;

// One axis of the context filter: output sample o is the weighted sum of
// `taps` consecutive inputs from first[o] (DESIGN.md, "Building the context
// volume"). The weights are the discrete Gaussian (Lindeberg's, as ITK's
// GaussianOperator builds it: e^-t I_k(t), cut where 1 - 0.01 of its mass is
// held, renormalised) of variance t = (sigma / spacing)^2, sigma half the
// context spacing, composed with linear interpolation at o (n - 1) / (m - 1)
// and with clamp-to-edge at the faces. An axis that does not shrink is the
// identity.
struct ContextAxisWeights {
    int taps = 1;
    std::vector<int64_t> first;
    std::vector<float> weights; // taps per output sample
};
ContextAxisWeights contextAxisWeights(int64_t inputCount, int64_t outputCount);

// Called on the streaming thread, in z order, with whole slices of the
// context volume (x fastest); the pointer is valid for the call only.
using ContextSlabSink = std::function<void(int64_t z0, int64_t depth, const int16_t* voxels)>;

// Streams the context volume of `scale` through `sink`, slab by slab, from
// one pass over `volume`: each input slice is filtered along y then x once
// (threads split its output rows) and added into the few output slices whose
// z kernel reaches it; an output slice leaves as soon as its last input
// slice is in. Memory beyond the volume: one slab of output plus the open
// output slices in float. `progress` gets the fraction done about 64 times.
// Returns false when cancelled (the sink has then seen a prefix).
bool streamContextVolume(const Volume& volume, const ContextScale& scale, const ContextSlabSink& sink,
                         const std::atomic<bool>* cancel = nullptr,
                         const std::function<void(double)>& progress = {}, int threads = 0,
                         int64_t slabBytes = int64_t(8) << 20);

} // namespace fovea
