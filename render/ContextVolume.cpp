#include "ContextVolume.h"

#include "ContextFilter.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace fovea {

ContextScale contextScale(const Volume& volume, int64_t budgetBytes, int maxTexture3D) {
    if (maxTexture3D < 2)
        throw InputError("the GPU's 3-D texture limit (" + std::to_string(maxTexture3D) +
                         ") is too small for a context volume");
    const Dims n = volume.dims();
    const int64_t largest = std::max({n.x, n.y, n.z});
    const double ratio = double(budgetBytes) / double(volume.byteCount());
    ContextScale s;
    s.factor = std::min({1.0, std::cbrt(ratio), double(maxTexture3D) / double(largest)});
    // The relative nudge keeps cbrt's rounding (cbrt(1/8) = 0.4999...) from
    // losing a whole sample.
    auto along = [&](int64_t count) {
        if (s.factor >= 1.0 || count < 2)
            return count;
        const int64_t m = int64_t(std::floor(double(count) * s.factor * (1.0 + 1e-12)));
        return std::min(count, std::max<int64_t>(2, m));
    };
    auto fit = [&] {
        s.dims = {along(n.x), along(n.y), along(n.z)};
        s.bytes = s.dims.x * s.dims.y * s.dims.z * int64_t(sizeof(int16_t));
    };
    fit();
    // Axes held at 2 samples take more than their share: shrink the others
    // further until the budget holds, or nothing can shrink.
    for (int i = 0; i < 4096 && s.bytes > budgetBytes && s.factor > 0; ++i) {
        s.factor *= 0.99;
        fit();
    }
    for (int a = 0; a < 3; ++a)
        s.spacing[a] = s.dims[a] > 1 ? volume.spacing[a] * double(n[a] - 1) / double(s.dims[a] - 1)
                                     : volume.spacing[a];
    if (s.bytes > budgetBytes)
        throw InputError("a GPU budget of " + formatBytes(budgetBytes) + " cannot hold even a " +
                         std::to_string(s.dims.x) + "x" + std::to_string(s.dims.y) + "x" +
                         std::to_string(s.dims.z) + " context volume");
    return s;
}

Volume makeContextVolume(const Volume& volume, const ContextScale& scale, const std::atomic<bool>* cancel,
                         const std::function<void(double)>& progress) {
    Volume out(scale.dims);
    out.spacing = scale.spacing;
    out.origin = volume.origin;
    out.direction = volume.direction;
    out.valueMap = volume.valueMap;
    if (scale.dims == volume.dims()) {
        std::memcpy(out.data(), volume.data(), size_t(volume.byteCount()));
        return out;
    }
    const int64_t slice = scale.dims.x * scale.dims.y;
    const bool built = streamContextVolume(
        volume, scale,
        [&](int64_t z0, int64_t depth, const int16_t* voxels) {
            std::copy_n(voxels, depth * slice, out.data() + z0 * slice);
        },
        cancel, progress);
    return built ? std::move(out) : Volume();
}

} // namespace fovea
