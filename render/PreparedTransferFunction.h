#pragma once

#include "ClassificationTable.h"
#include "EmptySpaceMap.h"
#include "MinMaxBlocks.h"
#include "Preintegration.h"
#include "TransferFunction.h"
#include "Volume.h"

#include <deque>
#include <memory>
#include <mutex>

namespace fovea {

// The per-TF state both passes need: the classification table and the
// empty-space map derived from it; for pre-integrated classification, the
// segment tables of the last few step ratios and an empty-space map whose
// blocks count as visible when the TF is visible within one grid bin of
// their values (a table read interpolates from grid points up to a bin
// away, so only then is a skipped segment's contribution exactly zero).
// Those are built on first use, by whichever thread asks first.
class PreparedTransferFunction {
  public:
    PreparedTransferFunction(const TransferFunction& tf, ValueMap valueMap, const MinMaxBlocks& blocks);
    PreparedTransferFunction(const TransferFunction& tf, const Volume& volume, const MinMaxBlocks& blocks)
        : PreparedTransferFunction(tf, volume.valueMap, blocks) {}

    ClassificationTable table;
    EmptySpaceMap emptySpace;

    std::shared_ptr<const PreintegrationTable>
    preintegrated(double ratio, int maxBins = PreintegrationTable::DefaultBins,
                  float refineThreshold = PreintegrationTable::DefaultRefineThreshold) const;
    std::shared_ptr<const EmptySpaceMap> preintegratedSpace(int maxBins = PreintegrationTable::DefaultBins) const;
    // A projection's empty-space map (EmptySpaceMap's projection form at the
    // table's flat end), for MIP or MinIP, built on first use.
    std::shared_ptr<const EmptySpaceMap> projectionSpace(Blend projection) const;
    // How many segment tables were built (tests: what a step change cost).
    int preintegratedBuilt() const;

  private:
    static constexpr size_t KeptTables = 3; // fine step, coarse drag step, a step factor
    const MinMaxBlocks& m_blocks;
    mutable std::mutex m_mutex;
    mutable std::deque<std::shared_ptr<const PreintegrationTable>> m_tables; // newest first
    mutable std::shared_ptr<const EmptySpaceMap> m_widened;
    mutable std::shared_ptr<const EmptySpaceMap> m_mipSpace, m_minIpSpace;
    mutable int m_widenedBy = 0;
    mutable int m_built = 0;
};

} // namespace fovea
