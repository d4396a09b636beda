#pragma once

// The pages of a volume on disk that the CPU pass holds, kept to the memory
// budget (DESIGN.md "Volumes larger than memory"). The kernel maps in every
// page a ray reads and would keep them all; after each pass the slabs it
// read become the most recent, and the least recently read slabs beyond the
// budget are let go (they stay in the file and the page cache). Before a
// pass, the slabs of its footprint not held are read ahead, so the rays'
// first touches find them in memory more often. While a pass runs it holds
// its footprint: casting it in strips held to the budget cost 10 to 20
// times the ROI time on vhf for 5 % less peak (DESIGN.md). An in-memory
// volume is left alone.

#include "Volume.h"
#include "VoxelWindow.h"

#include <cstdint>
#include <vector>

namespace fovea {

class VoxelResidency {
  public:
    // The budget is the storage policy's now (0: nothing is let go).
    explicit VoxelResidency(const Volume& volume);
    VoxelResidency(const Volume& volume, int64_t budgetBytes);

    // Before a pass that reads `box`: its slabs not held are read ahead.
    void willRead(const IndexBox& box);
    // After it: the box's slabs are held, and the least recently read
    // beyond the budget are let go.
    void didRead(const IndexBox& box);
    // What the held slabs come to (whole slabs, so at least the pages held).
    int64_t heldBytes() const { return m_held * m_slabBytes; }
    int64_t budgetBytes() const { return m_budget; }

  private:
    const Volume& m_volume;
    int64_t m_budget = 0, m_slabBytes = 0, m_held = 0;
    std::vector<uint64_t> m_lastRead; // per slab of Volume::ReleaseSlabSlices; 0: not held
    uint64_t m_clock = 0;
};

} // namespace fovea
