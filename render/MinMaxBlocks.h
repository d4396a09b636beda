#pragma once

#include "Volume.h"

#include <cstdint>
#include <vector>

namespace fovea {

// Stored-value min/max per block of BlockCells^3 cells, including the
// one-voxel apron that trilinear reads of the block's cells touch. Built once
// per volume; every TF change derives its empty-space map from it.
class MinMaxBlocks {
  public:
    static constexpr int BlockShift = 2;
    static constexpr int BlockCells = 1 << BlockShift;

    MinMaxBlocks() = default;
    explicit MinMaxBlocks(const Volume& volume);
    // Built from slices as they come (a context volume streamed to the GPU
    // has no whole CPU copy): every slice of `dims` once, in any order and
    // from one thread at a time, then finish().
    explicit MinMaxBlocks(Dims dims);
    void addSlices(int64_t z0, int64_t depth, const int16_t* voxels);
    void finish();

    // Blocks a grid of `dims` voxels has, and the bytes each takes here.
    static int64_t blockCountFor(Dims dims);
    static constexpr int64_t BytesPerBlock = 2 * sizeof(int16_t) + sizeof(int32_t);

    Dims blockDims() const { return m_blockDims; }
    int64_t blockCount() const { return m_blockDims.x * m_blockDims.y * m_blockDims.z; }
    int64_t blockIndex(int64_t bx, int64_t by, int64_t bz) const {
        return bx + m_blockDims.x * (by + m_blockDims.y * bz);
    }
    int16_t minAt(int64_t block) const { return m_min[size_t(block)]; }
    int16_t maxAt(int64_t block) const { return m_max[size_t(block)]; }
    // Per block, min in the low and max in the high 16 bits (the packet
    // kernel gathers both at once).
    const int32_t* packedRanges() const { return m_ranges.data(); }
    // Stored range of the whole volume.
    int storedMin() const { return m_storedMin; }
    int storedMax() const { return m_storedMax; }

  private:
    Dims m_dims, m_blockDims;
    std::vector<int16_t> m_min, m_max;
    std::vector<int32_t> m_ranges;
    int m_storedMin = 0, m_storedMax = 0;
};

} // namespace fovea
