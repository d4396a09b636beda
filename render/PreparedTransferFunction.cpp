#include "PreparedTransferFunction.h"

#include <algorithm>

namespace fovea {

PreparedTransferFunction::PreparedTransferFunction(const TransferFunction& tf, const Volume& volume,
                                                   const MinMaxBlocks& blocks)
    : table(tf, volume.valueMap, blocks.storedMin(), blocks.storedMax()), emptySpace(blocks, table),
      m_blocks(blocks) {}

std::shared_ptr<const PreintegrationTable> PreparedTransferFunction::preintegrated(double ratio) const {
    const std::lock_guard lock(m_mutex);
    const auto held = std::find_if(m_tables.begin(), m_tables.end(), [&](const auto& t) { return t->ratio() == ratio; });
    if (held != m_tables.end()) {
        std::rotate(m_tables.begin(), held, held + 1);
        return m_tables.front();
    }
    m_tables.push_front(std::make_shared<const PreintegrationTable>(table, ratio));
    ++m_built;
    while (m_tables.size() > KeptTables)
        m_tables.pop_back();
    return m_tables.front();
}

const EmptySpaceMap& PreparedTransferFunction::preintegratedSpace() const {
    const std::lock_guard lock(m_mutex);
    if (!m_widened) {
        // The bin width depends only on the stored range, not on the ratio.
        m_widened.emplace(m_blocks, table, PreintegrationTable::binWidthFor(table.size()));
    }
    return *m_widened;
}

int PreparedTransferFunction::preintegratedBuilt() const {
    const std::lock_guard lock(m_mutex);
    return m_built;
}

} // namespace fovea
