#include "EmptySpaceMap.h"

#include <algorithm>

namespace fovea {

EmptySpaceMap::EmptySpaceMap(const MinMaxBlocks& blocks, const ClassificationTable& table)
    : m_blockDims(blocks.blockDims()) {
    const int64_t n = blocks.blockCount();
    // Four bytes of padding: the packet kernel gathers 32 bits per block.
    m_distance.assign(size_t(n) + 4, 255);
    for (int64_t b = 0; b < n; ++b)
        if (table.anyVisible(blocks.minAt(b), blocks.maxAt(b))) {
            m_distance[size_t(b)] = 0;
            ++m_visible;
        }

    // Two-pass chamfer over the 26-neighbourhood with unit weights: exact
    // chessboard distance.
    const Dims d = m_blockDims;
    auto pass = [&](int dir) {
        const int64_t zBegin = dir > 0 ? 0 : d.z - 1, zEnd = dir > 0 ? d.z : -1;
        const int64_t yBegin = dir > 0 ? 0 : d.y - 1, yEnd = dir > 0 ? d.y : -1;
        const int64_t xBegin = dir > 0 ? 0 : d.x - 1, xEnd = dir > 0 ? d.x : -1;
        for (int64_t z = zBegin; z != zEnd; z += dir)
            for (int64_t y = yBegin; y != yEnd; y += dir)
                for (int64_t x = xBegin; x != xEnd; x += dir) {
                    uint8_t& here = m_distance[size_t(blocks.blockIndex(x, y, z))];
                    if (here == 0)
                        continue;
                    int best = here;
                    // Neighbours already visited in this scan order.
                    for (int dz = -1; dz <= 0; ++dz)
                        for (int dy = -1; dy <= 1; ++dy)
                            for (int dx = -1; dx <= 1; ++dx) {
                                if (dz == 0 && (dy > 0 || (dy == 0 && dx >= 0)))
                                    continue;
                                const int64_t nx = x + dir * dx, ny = y + dir * dy, nz = z + dir * dz;
                                if (nx < 0 || ny < 0 || nz < 0 || nx >= d.x || ny >= d.y || nz >= d.z)
                                    continue;
                                best = std::min(best, m_distance[size_t(blocks.blockIndex(nx, ny, nz))] + 1);
                            }
                    here = uint8_t(std::min(best, 255));
                }
    };
    pass(+1);
    pass(-1);
}

} // namespace fovea
