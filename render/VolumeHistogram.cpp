#include "VolumeHistogram.h"

#include "ParallelRows.h"

#include <algorithm>
#include <mutex>

namespace fovea {

VolumeHistogram volumeHistogram(const Volume& volume, int bins, const std::atomic<bool>* cancel) {
    VolumeHistogram h;
    if (volume.isEmpty() || bins < 1)
        return h;
    const Dims d = volume.dims();
    const int64_t slice = d.x * d.y;
    const int16_t* voxels = volume.data();
    std::mutex merge;
    int lo = INT16_MAX, hi = INT16_MIN;
    runInterleavedRows(int(d.z), 0, [&](int k) {
        const auto [mn, mx] = std::minmax_element(voxels + k * slice, voxels + (k + 1) * slice);
        volume.releaseResidentPages(k, k + 1);
        const std::lock_guard lock(merge);
        lo = std::min<int>(lo, *mn);
        hi = std::max<int>(hi, *mx);
    }, cancel, 16);
    if (cancel && cancel->load())
        return {};
    // Stored values are whole numbers: no more bins than values.
    const int count = std::min(bins, hi - lo + 1);
    std::vector<int64_t> counts(size_t(count), 0);
    const double perBin = double(hi - lo + 1) / double(count);
    runInterleavedRows(int(d.z), 0, [&](int k) {
        std::vector<int64_t> local(size_t(count), 0);
        for (const int16_t* v = voxels + k * slice; v < voxels + (k + 1) * slice; ++v)
            ++local[size_t(std::min(count - 1, int(double(*v - lo) / perBin)))];
        volume.releaseResidentPages(k, k + 1); // counted: a volume on disk lets go of it
        const std::lock_guard lock(merge);
        for (size_t b = 0; b < local.size(); ++b)
            counts[b] += local[b];
    }, cancel, 16);
    if (cancel && cancel->load())
        return {};
    const double a = volume.valueMap.toValue(lo), b = volume.valueMap.toValue(double(hi) + 1);
    h.minValue = std::min(a, b);
    h.maxValue = std::max(a, b);
    h.counts = std::move(counts);
    if (volume.valueMap.scale < 0)
        std::reverse(h.counts.begin(), h.counts.end());
    return h;
}

} // namespace fovea
