#pragma once

#include "Blend.h"
#include "ClassificationTable.h"
#include "MinMaxBlocks.h"

#include <cstdint>
#include <vector>

namespace fovea {

// Per TF, an anisotropic Chebyshev distance field over the min/max blocks:
// for every block and each of the 8 direction octants, the edge (in blocks,
// capped at 255) of the largest cube of clear blocks that starts at the block
// and extends in that octant's directions; 0 for blocks the TF makes visible.
// A ray whose direction lies in octant o, in a block with distance d > 0, may
// jump to where it leaves that cube: every sample inside contributes nothing,
// so skipping never changes a pixel. Along a wall the one-sided cube grows
// away from it, so rays grazing a structure still take long steps.
class EmptySpaceMap {
  public:
    // Octant index: bit 0 set for +x, bit 1 for +y, bit 2 for +z directions.
    static int octantOf(float dx, float dy, float dz) {
        return (dx > 0 ? 1 : 0) | (dy > 0 ? 2 : 0) | (dz > 0 ? 4 : 0);
    }

    EmptySpaceMap() = default;
    // `widen`: a block counts as visible when the TF is visible within this
    // many stored units of its values (pre-integrated tables read that far).
    EmptySpaceMap(const MinMaxBlocks& blocks, const ClassificationTable& table, int widen = 0);
    // For a projection (MIP or MinIP): a block is clear when all its values
    // lie in the table's flat end that no extreme there can leave
    // (MarchContext::projectionFloor): below `floor` for a MIP, above it for
    // a MinIP, by ProjectionSkipMargin.
    EmptySpaceMap(const MinMaxBlocks& blocks, Blend projection, float floor);

    Dims blockDims() const { return m_blockDims; }
    uint8_t distanceAt(int64_t block, int octant) const { return m_distance[size_t(octant * m_blockCount + block)]; }
    // One map per octant (a frame's rays mostly share one or two octants, so
    // this keeps the bytes they read together), padded for 32-bit reads.
    const uint8_t* distances() const { return m_distance.data(); }
    int64_t visibleBlockCount() const { return m_visible; }

  private:
    template <class Visible> void build(const MinMaxBlocks& blocks, Visible visible);
    void fillOctant(int octant);

    Dims m_blockDims;
    int64_t m_blockCount = 0;
    std::vector<uint8_t> m_distance;
    int64_t m_visible = 0;
};

} // namespace fovea
