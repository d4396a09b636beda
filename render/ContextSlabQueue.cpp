#include "ContextSlabQueue.h"

namespace fovea {

void ContextSlabQueue::setWaker(std::function<void()> wake, int64_t capBytes) {
    const std::lock_guard lock(m_mutex);
    m_wake = std::move(wake);
    m_capBytes = capBytes;
}

bool ContextSlabQueue::push(int64_t z0, int64_t depth, const int16_t* voxels, int64_t count) {
    std::function<void()> wake;
    {
        std::unique_lock lock(m_mutex);
        if (m_wake)
            m_taken.wait(lock, [&] { return m_aborted || m_bytes <= m_capBytes; });
        if (m_aborted)
            return false;
        m_slabs.push_back({z0, depth, std::vector<int16_t>(voxels, voxels + count)});
        m_bytes += count * int64_t(sizeof(int16_t));
        wake = m_wake;
    }
    if (wake)
        wake();
    return true;
}

std::vector<ContextSlabQueue::Slab> ContextSlabQueue::takeAll() {
    std::vector<Slab> taken;
    {
        const std::lock_guard lock(m_mutex);
        taken.assign(std::make_move_iterator(m_slabs.begin()), std::make_move_iterator(m_slabs.end()));
        m_slabs.clear();
        m_bytes = 0;
    }
    m_taken.notify_all();
    return taken;
}

void ContextSlabQueue::abort() {
    {
        const std::lock_guard lock(m_mutex);
        m_aborted = true;
        m_slabs.clear();
        m_bytes = 0;
    }
    m_taken.notify_all();
}

void ContextSlabQueue::reset() {
    const std::lock_guard lock(m_mutex);
    m_aborted = false;
    m_slabs.clear();
    m_bytes = 0;
}

} // namespace fovea
