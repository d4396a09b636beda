#include "VoxelResidency.h"

#include <algorithm>
#include <numeric>
#include <sys/mman.h>
#include <unistd.h>

namespace fovea {
namespace {

constexpr int64_t Slab = Volume::ReleaseSlabSlices;

} // namespace

VoxelResidency::VoxelResidency(const Volume& volume)
    : VoxelResidency(volume, voxelStoragePolicy().memoryBudgetBytes) {}

VoxelResidency::VoxelResidency(const Volume& volume, int64_t budgetBytes)
    : m_volume(volume), m_budget(std::max<int64_t>(budgetBytes, 0)) {
    if (!volume.onDisk())
        return;
    const Dims d = volume.dims();
    m_slabBytes = d.x * d.y * Slab * int64_t(sizeof(int16_t));
    m_lastRead.assign(size_t((d.z + Slab - 1) / Slab), 0);
}

void VoxelResidency::willRead(const IndexBox& box) {
    if (m_lastRead.empty() || box.empty())
        return;
    const Dims d = m_volume.dims();
    const int64_t row = d.x * int64_t(sizeof(int16_t)), slice = row * d.y;
    const auto page = uintptr_t(::sysconf(_SC_PAGESIZE));
    const auto base = reinterpret_cast<uintptr_t>(m_volume.data());
    for (int64_t s = box.lo[2] / Slab; s <= box.hi[2] / Slab; ++s) {
        if (m_lastRead[size_t(s)] != 0)
            continue;
        const int64_t z0 = std::max(box.lo[2], s * Slab),
                      z1 = std::min(box.hi[2], s * Slab + Slab - 1);
        for (int64_t z = z0; z <= z1; ++z) {
            // The box's rows of the slice: the rays read nothing else there.
            const uintptr_t from = base + uintptr_t(z * slice + box.lo[1] * row);
            const uintptr_t to = base + uintptr_t(z * slice + (box.hi[1] + 1) * row);
            const uintptr_t start = from / page * page;
            ::madvise(reinterpret_cast<void*>(start), to - start, MADV_WILLNEED);
        }
    }
}

void VoxelResidency::didRead(const IndexBox& box) {
    if (m_lastRead.empty() || box.empty() || m_budget <= 0)
        return;
    ++m_clock;
    for (int64_t s = box.lo[2] / Slab; s <= box.hi[2] / Slab; ++s) {
        m_held += m_lastRead[size_t(s)] == 0;
        m_lastRead[size_t(s)] = m_clock;
    }
    if (heldBytes() <= m_budget)
        return;
    // Oldest first; among slabs read by the same pass, the far end of the
    // volume first, so that the next pass finds a contiguous run held.
    std::vector<int64_t> order(m_lastRead.size());
    std::iota(order.begin(), order.end(), int64_t(0));
    std::stable_sort(order.begin(), order.end(), [&](int64_t a, int64_t b) {
        return m_lastRead[size_t(a)] != m_lastRead[size_t(b)]
                   ? m_lastRead[size_t(a)] < m_lastRead[size_t(b)]
                   : a > b;
    });
    for (const int64_t s : order) {
        if (heldBytes() <= m_budget)
            break;
        if (m_lastRead[size_t(s)] == 0)
            continue;
        m_volume.releaseResidentPages(s * Slab, s * Slab + Slab);
        m_lastRead[size_t(s)] = 0;
        --m_held;
    }
}

} // namespace fovea
