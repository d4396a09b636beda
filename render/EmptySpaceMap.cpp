#include "EmptySpaceMap.h"

#include "ParallelRows.h"

#include <algorithm>

namespace fovea {

EmptySpaceMap::EmptySpaceMap(const MinMaxBlocks& blocks, const ClassificationTable& table, int widen) {
    build(blocks, [&](int64_t b) { return table.anyVisible(blocks.minAt(b) - widen, blocks.maxAt(b) + widen); });
}

EmptySpaceMap::EmptySpaceMap(const MinMaxBlocks& blocks, Blend projection, float floor) {
    const bool highest = projection == Blend::Mip;
    build(blocks, [&](int64_t b) {
        return highest ? !(float(blocks.maxAt(b)) + ProjectionSkipMargin <= floor)
                       : !(float(blocks.minAt(b)) - ProjectionSkipMargin >= floor);
    });
}

template <class Visible> void EmptySpaceMap::build(const MinMaxBlocks& blocks, Visible visible) {
    m_blockDims = blocks.blockDims();
    m_blockCount = blocks.blockCount();
    const int64_t n = blocks.blockCount();
    // Four bytes of padding: the packet kernel gathers 32 bits per lookup.
    m_distance.assign(size_t(n) * 8 + 4, 1);
    for (int64_t b = 0; b < n; ++b)
        if (visible(b)) {
            for (int octant = 0; octant < 8; ++octant)
                m_distance[size_t(octant * n + b)] = 0;
            ++m_visible;
        }
    // Each octant writes its own map: they fill in parallel.
    runInterleavedRows(8, 0, [this](int octant) { fillOctant(octant); });
}

// The largest clear cube starting at a block grows by one over the smallest of
// its 7 neighbours further along the octant (the 3-D "largest square" rule);
// beyond the grid nothing is visible.
void EmptySpaceMap::fillOctant(int octant) {
    const Dims d = m_blockDims;
    const int sx = (octant & 1) ? 1 : -1, sy = (octant & 2) ? 1 : -1, sz = (octant & 4) ? 1 : -1;
    uint8_t* map = m_distance.data() + octant * m_blockCount;
    const int64_t ox = sx, oy = sy * d.x, oz = sz * d.x * d.y;
    // Visit blocks so that the neighbours along the octant come first.
    for (int64_t iz = 0; iz < d.z; ++iz) {
        const int64_t z = sz > 0 ? d.z - 1 - iz : iz;
        const bool inZ = iz > 0;
        for (int64_t iy = 0; iy < d.y; ++iy) {
            const int64_t y = sy > 0 ? d.y - 1 - iy : iy;
            const bool inY = iy > 0;
            for (int64_t ix = 0; ix < d.x; ++ix) {
                const int64_t x = sx > 0 ? d.x - 1 - ix : ix;
                const int64_t i = x + d.x * (y + d.y * z);
                if (map[i] == 0)
                    continue;
                const bool inX = ix > 0;
                // A neighbour off the grid counts as clear as can be (255).
                auto at = [&](bool inside, int64_t offset) { return inside ? int(map[i + offset]) : 255; };
                const int smallest = std::min({at(inX, ox), at(inY, oy), at(inZ, oz), at(inX && inY, ox + oy),
                                               at(inX && inZ, ox + oz), at(inY && inZ, oy + oz),
                                               at(inX && inY && inZ, ox + oy + oz)});
                map[i] = uint8_t(std::min(smallest + 1, 255));
            }
        }
    }
}

} // namespace fovea
