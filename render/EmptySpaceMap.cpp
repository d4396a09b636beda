#include "EmptySpaceMap.h"

#include <algorithm>

namespace fovea {

EmptySpaceMap::EmptySpaceMap(const MinMaxBlocks& blocks, const ClassificationTable& table)
    : m_blockDims(blocks.blockDims()), m_blockCount(blocks.blockCount()) {
    const int64_t n = blocks.blockCount();
    // Four bytes of padding: the packet kernel gathers 32 bits per lookup.
    m_distance.assign(size_t(n) * 8 + 4, 1);
    for (int64_t b = 0; b < n; ++b)
        if (table.anyVisible(blocks.minAt(b), blocks.maxAt(b))) {
            for (int octant = 0; octant < 8; ++octant)
                m_distance[size_t(octant * n + b)] = 0;
            ++m_visible;
        }
    for (int octant = 0; octant < 8; ++octant)
        fillOctant(octant);
}

// The largest clear cube starting at a block grows by one over the smallest of
// its 7 neighbours further along the octant (the 3-D "largest square" rule);
// beyond the grid nothing is visible.
void EmptySpaceMap::fillOctant(int octant) {
    const Dims d = m_blockDims;
    const int sx = (octant & 1) ? 1 : -1, sy = (octant & 2) ? 1 : -1, sz = (octant & 4) ? 1 : -1;
    auto at = [&](int64_t x, int64_t y, int64_t z) -> int {
        if (x < 0 || y < 0 || z < 0 || x >= d.x || y >= d.y || z >= d.z)
            return 255;
        return m_distance[size_t(octant * m_blockCount + x + d.x * (y + d.y * z))];
    };
    // Visit blocks so that the neighbours along the octant come first.
    for (int64_t iz = 0; iz < d.z; ++iz) {
        const int64_t z = sz > 0 ? d.z - 1 - iz : iz;
        for (int64_t iy = 0; iy < d.y; ++iy) {
            const int64_t y = sy > 0 ? d.y - 1 - iy : iy;
            for (int64_t ix = 0; ix < d.x; ++ix) {
                const int64_t x = sx > 0 ? d.x - 1 - ix : ix;
                uint8_t& here = m_distance[size_t(octant * m_blockCount + x + d.x * (y + d.y * z))];
                if (here == 0)
                    continue;
                int smallest = 255;
                for (int corner = 1; corner < 8; ++corner)
                    smallest = std::min(smallest, at(x + ((corner & 1) ? sx : 0), y + ((corner & 2) ? sy : 0),
                                                     z + ((corner & 4) ? sz : 0)));
                here = uint8_t(std::min(smallest + 1, 255));
            }
        }
    }
}

} // namespace fovea
