#pragma once

// A box of a volume's voxels held in memory: what the CPU pass reads when
// the volume itself is not (out of core, DESIGN.md "Volumes larger than
// memory"). The whole volume is the window of an in-memory Volume.

#include "Volume.h"

#include <algorithm>
#include <cstdint>

namespace fovea {

// Voxel indices lo..hi (inclusive) along each axis; empty when any hi < lo.
struct IndexBox {
    int64_t lo[3] = {0, 0, 0};
    int64_t hi[3] = {-1, -1, -1};

    static IndexBox whole(Dims dims) { return {{0, 0, 0}, {dims.x - 1, dims.y - 1, dims.z - 1}}; }
    bool empty() const { return hi[0] < lo[0] || hi[1] < lo[1] || hi[2] < lo[2]; }
    int64_t extent(int axis) const { return empty() ? 0 : hi[axis] - lo[axis] + 1; }
    int64_t voxelCount() const { return extent(0) * extent(1) * extent(2); }
    bool contains(const IndexBox& inner) const {
        if (inner.empty())
            return true;
        for (int a = 0; a < 3; ++a)
            if (inner.lo[a] < lo[a] || inner.hi[a] > hi[a])
                return false;
        return true;
    }
    friend bool operator==(const IndexBox&, const IndexBox&) = default;
};

// The smallest box holding both.
inline IndexBox enclosing(const IndexBox& a, const IndexBox& b) {
    if (a.empty())
        return b;
    if (b.empty())
        return a;
    IndexBox u;
    for (int axis = 0; axis < 3; ++axis) {
        u.lo[axis] = std::min(a.lo[axis], b.lo[axis]);
        u.hi[axis] = std::max(a.hi[axis], b.hi[axis]);
    }
    return u;
}

// The voxels of `box`, x fastest, rows of box.extent(0) voxels.
struct VoxelWindow {
    const int16_t* data = nullptr;
    IndexBox box;

    static VoxelWindow of(const Volume& volume) {
        return {volume.data(), IndexBox::whole(volume.dims())};
    }
};

} // namespace fovea
