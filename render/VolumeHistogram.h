#pragma once

#include "Volume.h"

#include <atomic>
#include <vector>

namespace fovea {

// How many voxels hold each range of values: `bins` equal ranges over the
// volume's stored minimum to maximum, counted on the render threads, for
// the transfer-function editor to draw under its points (on a log scale).
struct VolumeHistogram {
    double minValue = 0, maxValue = 0; // data values (the value map applied)
    std::vector<int64_t> counts;
    double binWidth() const { return counts.empty() ? 0 : (maxValue - minValue) / double(counts.size()); }
};
// Empty when cancelled.
VolumeHistogram volumeHistogram(const Volume& volume, int bins = 256, const std::atomic<bool>* cancel = nullptr);

} // namespace fovea
