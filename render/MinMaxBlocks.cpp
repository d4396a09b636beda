#include "MinMaxBlocks.h"

#include "ParallelRows.h"

#include <algorithm>

namespace fovea {
namespace {

int64_t blocksAlong(int64_t voxels) {
    const int64_t cells = std::max<int64_t>(voxels - 1, 1);
    return (cells + MinMaxBlocks::BlockCells - 1) / MinMaxBlocks::BlockCells;
}

} // namespace

int64_t MinMaxBlocks::blockCountFor(Dims dims) {
    return blocksAlong(dims.x) * blocksAlong(dims.y) * blocksAlong(dims.z);
}

MinMaxBlocks::MinMaxBlocks(const Volume& volume) : MinMaxBlocks(volume.dims()) {
    // A volume on disk goes by in slabs that are let go of once read, so the
    // process never holds more of it than a slab.
    const Dims d = volume.dims();
    const int64_t slab = volume.onDisk() ? Volume::ReleaseSlabSlices : d.z;
    for (int64_t z = 0; z < d.z; z += slab) {
        const int64_t depth = std::min(slab, d.z - z);
        addSlices(z, depth, volume.data() + z * d.x * d.y);
        volume.releaseResidentPages(z, z + depth);
    }
    finish();
}

MinMaxBlocks::MinMaxBlocks(Dims dims) : m_dims(dims) {
    m_blockDims = {blocksAlong(dims.x), blocksAlong(dims.y), blocksAlong(dims.z)};
    m_min.assign(size_t(blockCount()), INT16_MAX);
    m_max.assign(size_t(blockCount()), INT16_MIN);
}

// Slice z belongs to block z / 4 and, on a block border, to the block below
// too (the apron); threads split the block rows, so no two touch one block.
void MinMaxBlocks::addSlices(int64_t z0, int64_t depth, const int16_t* voxels) {
    const Dims d = m_dims;
    runInterleavedRows(int(m_blockDims.y), 0, [&](int by) {
        const int64_t j0 = int64_t(by) * BlockCells, j1 = std::min(j0 + BlockCells, d.y - 1);
        for (int64_t z = z0; z < z0 + depth; ++z) {
            const int16_t* slice = voxels + (z - z0) * d.x * d.y;
            const int64_t upper = z / BlockCells;
            const int64_t lower = z % BlockCells == 0 ? upper - 1 : upper;
            for (int64_t bx = 0; bx < m_blockDims.x; ++bx) {
                const int64_t i0 = bx * BlockCells, i1 = std::min(i0 + BlockCells, d.x - 1);
                int16_t lo = INT16_MAX, hi = INT16_MIN;
                for (int64_t j = j0; j <= j1; ++j) {
                    const int16_t* row = slice + j * d.x;
                    for (int64_t i = i0; i <= i1; ++i) {
                        lo = std::min(lo, row[i]);
                        hi = std::max(hi, row[i]);
                    }
                }
                for (int64_t bz = std::max<int64_t>(lower, 0); bz <= std::min(upper, m_blockDims.z - 1); ++bz) {
                    const size_t b = size_t(blockIndex(bx, by, bz));
                    m_min[b] = std::min(m_min[b], lo);
                    m_max[b] = std::max(m_max[b], hi);
                }
            }
        }
    });
}

void MinMaxBlocks::finish() {
    m_ranges.resize(m_min.size());
    for (size_t b = 0; b < m_min.size(); ++b)
        m_ranges[b] = int32_t(uint32_t(uint16_t(m_min[b])) | (uint32_t(uint16_t(m_max[b])) << 16));
    m_storedMin = *std::min_element(m_min.begin(), m_min.end());
    m_storedMax = *std::max_element(m_max.begin(), m_max.end());
}

} // namespace fovea
