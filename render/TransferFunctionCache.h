#pragma once

#include "CpuRayCaster.h"
#include "MinMaxBlocks.h"
#include "TransferFunction.h"
#include "Volume.h"
#include "VoxelResidency.h"

#include <deque>
#include <memory>
#include <optional>
#include <utility>

namespace fovea {

// The CPU pass's per-volume classification state, the one cache of it that
// the workstation and the command line share: the min/max blocks (built on
// first use, so off the GUI thread when a pool job asks first) and the
// prepared tables of the last few transfer functions, so that the primary
// and the lens TF alternate without rebuilding, and which pages of a volume
// on disk it holds. Used by one thread at a time.
class TransferFunctionCache {
  public:
    explicit TransferFunctionCache(std::shared_ptr<const Volume> volume, size_t capacity = 2);

    const Volume& volume() const { return *m_volume; }
    const MinMaxBlocks& blocks();
    // The pages of a volume on disk the CPU pass holds (VoxelResidency.h).
    VoxelResidency& residency() { return m_residency; }
    // The table and empty-space map for `tf`, built when it is not held; the
    // least recently used table goes when the cache is full.
    const PreparedTransferFunction& prepare(const TransferFunction& tf);
    int tablesBuilt() const { return m_built; } // tests: what a TF change cost

  private:
    std::shared_ptr<const Volume> m_volume;
    size_t m_capacity;
    std::optional<MinMaxBlocks> m_blocks;
    VoxelResidency m_residency;
    std::deque<std::pair<TransferFunction, std::unique_ptr<PreparedTransferFunction>>> m_tables; // newest first
    int m_built = 0;
};

} // namespace fovea
