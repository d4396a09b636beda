#pragma once

#include "ClassificationTable.h"
#include "MinMaxBlocks.h"

#include <cstdint>
#include <vector>

namespace fovea {

// Per TF: for every block, the Chebyshev distance (in blocks, capped at 255)
// to the nearest block the TF makes visible; 0 for visible blocks. A ray in a
// block at distance d may jump to the exit of the (2d-1)^3 blocks around it,
// all of which contribute nothing, so skipping never changes a pixel.
class EmptySpaceMap {
  public:
    EmptySpaceMap() = default;
    EmptySpaceMap(const MinMaxBlocks& blocks, const ClassificationTable& table);

    Dims blockDims() const { return m_blockDims; }
    uint8_t distanceAt(int64_t block) const { return m_distance[size_t(block)]; }
    const uint8_t* distances() const { return m_distance.data(); }
    int64_t visibleBlockCount() const { return m_visible; }

  private:
    Dims m_blockDims;
    std::vector<uint8_t> m_distance;
    int64_t m_visible = 0;
};

} // namespace fovea
