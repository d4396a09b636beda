#include "TransferFunctionCache.h"

#include <algorithm>

namespace fovea {

TransferFunctionCache::TransferFunctionCache(std::shared_ptr<const Volume> volume, size_t capacity)
    : m_volume(std::move(volume)), m_capacity(std::max<size_t>(capacity, 1)), m_residency(*m_volume) {}

const MinMaxBlocks& TransferFunctionCache::blocks() {
    if (!m_blocks)
        m_blocks.emplace(*m_volume);
    return *m_blocks;
}

const PreparedTransferFunction& TransferFunctionCache::prepare(const TransferFunction& tf) {
    const auto held = std::find_if(m_tables.begin(), m_tables.end(), [&](const auto& entry) { return entry.first == tf; });
    if (held != m_tables.end()) {
        if (held != m_tables.begin())
            std::rotate(m_tables.begin(), held, held + 1);
        return *m_tables.front().second;
    }
    auto table = std::make_unique<PreparedTransferFunction>(tf, *m_volume, blocks());
    ++m_built;
    m_tables.emplace_front(tf, std::move(table));
    while (m_tables.size() > m_capacity)
        m_tables.pop_back();
    return *m_tables.front().second;
}

} // namespace fovea
