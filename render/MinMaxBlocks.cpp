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

MinMaxBlocks::MinMaxBlocks(const Volume& volume) {
    const Dims d = volume.dims();
    m_blockDims = {blocksAlong(d.x), blocksAlong(d.y), blocksAlong(d.z)};
    m_min.assign(size_t(blockCount()), 0);
    m_max.assign(size_t(blockCount()), 0);
    const int16_t* voxels = volume.data();
    const VoxelGrid& grid = volume.grid();

    runInterleavedRows(int(m_blockDims.z), 0, [&](int bz) {
        const int64_t k0 = int64_t(bz) * BlockCells, k1 = std::min(k0 + BlockCells, d.z - 1);
        for (int64_t by = 0; by < m_blockDims.y; ++by) {
            const int64_t j0 = by * BlockCells, j1 = std::min(j0 + BlockCells, d.y - 1);
            for (int64_t bx = 0; bx < m_blockDims.x; ++bx) {
                const int64_t i0 = bx * BlockCells, i1 = std::min(i0 + BlockCells, d.x - 1);
                int16_t lo = INT16_MAX, hi = INT16_MIN;
                for (int64_t k = k0; k <= k1; ++k)
                    for (int64_t j = j0; j <= j1; ++j) {
                        const int16_t* row = voxels + grid.index(0, j, k);
                        for (int64_t i = i0; i <= i1; ++i) {
                            lo = std::min(lo, row[i]);
                            hi = std::max(hi, row[i]);
                        }
                    }
                const size_t b = size_t(blockIndex(bx, by, bz));
                m_min[b] = lo;
                m_max[b] = hi;
            }
        }
    });
    m_ranges.resize(m_min.size());
    for (size_t b = 0; b < m_min.size(); ++b)
        m_ranges[b] = int32_t(uint32_t(uint16_t(m_min[b])) | (uint32_t(uint16_t(m_max[b])) << 16));
    m_storedMin = *std::min_element(m_min.begin(), m_min.end());
    m_storedMax = *std::max_element(m_max.begin(), m_max.end());
}

} // namespace fovea
