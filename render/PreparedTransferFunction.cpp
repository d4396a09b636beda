#include "PreparedTransferFunction.h"

#include <algorithm>

namespace fovea {

PreparedTransferFunction::PreparedTransferFunction(const TransferFunction& tf, ValueMap valueMap,
                                                   const MinMaxBlocks& blocks)
    : table(tf, valueMap, blocks.storedMin(), blocks.storedMax()), emptySpace(blocks, table),
      m_blocks(blocks) {}

std::shared_ptr<const PreintegrationTable> PreparedTransferFunction::preintegrated(double ratio, int maxBins,
                                                                                   float refineThreshold) const {
    const std::lock_guard lock(m_mutex);
    const int bin = PreintegrationTable::binWidthFor(table.size(), maxBins);
    const auto held = std::find_if(m_tables.begin(), m_tables.end(),
                                   [&](const auto& t) {
                                       return t->stepRatio() == ratio && t->binWidth() == bin &&
                                              t->refineThreshold() == refineThreshold;
                                   });
    if (held != m_tables.end()) {
        std::rotate(m_tables.begin(), held, held + 1);
        return m_tables.front();
    }
    m_tables.push_front(std::make_shared<const PreintegrationTable>(table, ratio, maxBins, 0, refineThreshold));
    ++m_built;
    while (m_tables.size() > KeptTables)
        m_tables.pop_back();
    return m_tables.front();
}

std::shared_ptr<const EmptySpaceMap> PreparedTransferFunction::preintegratedSpace(int maxBins) const {
    const std::lock_guard lock(m_mutex);
    // The bin width depends only on the stored range, not on the ratio.
    const int bin = PreintegrationTable::binWidthFor(table.size(), maxBins);
    if (!m_widened || m_widenedBy != bin) {
        m_widened = std::make_shared<const EmptySpaceMap>(m_blocks, table, bin);
        m_widenedBy = bin;
    }
    return m_widened;
}

std::shared_ptr<const EmptySpaceMap> PreparedTransferFunction::projectionSpace(Blend projection) const {
    const std::lock_guard lock(m_mutex);
    const bool highest = projection == Blend::Mip;
    std::shared_ptr<const EmptySpaceMap>& map = highest ? m_mipSpace : m_minIpSpace;
    if (!map) // a MIP's floor is where a MinIP stops, and the other way round
        map = std::make_shared<const EmptySpaceMap>(
            m_blocks, projection, float(table.projectionStop(highest ? Blend::MinIp : Blend::Mip)));
    return map;
}

int PreparedTransferFunction::preintegratedBuilt() const {
    const std::lock_guard lock(m_mutex);
    return m_built;
}

} // namespace fovea
