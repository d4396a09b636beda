#include "Volume.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <cstdlib>
#include <new>

#include <sys/mman.h>
#include <sstream>

namespace fovea {

VoxelGrid::VoxelGrid(Dims dims) : m_dims(dims) {
    if (dims.x < 1 || dims.y < 1 || dims.z < 1)
        throw InputError("volume dimensions must be at least 1 (got " + std::to_string(dims.x) +
                         "x" + std::to_string(dims.y) + "x" + std::to_string(dims.z) + ")");
    int64_t xy = 0;
    if (__builtin_mul_overflow(dims.x, dims.y, &xy) || __builtin_mul_overflow(xy, dims.z, &m_count))
        throw InputError("volume of " + std::to_string(dims.x) + "x" + std::to_string(dims.y) +
                         "x" + std::to_string(dims.z) + " voxels overflows a 64-bit voxel count");
}

namespace {

int64_t limitFromEnvironment() {
    const char* mib = std::getenv("FOVEA_MEMORY_LIMIT_MIB");
    if (!mib)
        return 0;
    char* end = nullptr;
    const long long v = std::strtoll(mib, &end, 10);
    return end != mib && *end == 0 && v > 0 && v < (int64_t(1) << 43) ? int64_t(v) << 20 : 0;
}

std::atomic<int64_t>& memoryLimit() {
    static std::atomic<int64_t> limit{limitFromEnvironment()};
    return limit;
}

int64_t memAvailable() {
    std::ifstream meminfo("/proc/meminfo");
    std::string key;
    int64_t kib = 0;
    std::string unit;
    while (meminfo >> key >> kib >> unit) {
        if (key == "MemAvailable:")
            return kib * 1024;
    }
    return 0;
}

} // namespace

int64_t availableMemoryBytes() {
    const int64_t available = memAvailable();
    const int64_t limit = memoryLimit().load();
    if (limit <= 0)
        return available;
    return available > 0 ? std::min(available, limit) : limit;
}

void setMemoryLimitBytes(int64_t bytes) { memoryLimit() = std::max<int64_t>(bytes, 0); }

MemoryPlan& MemoryPlan::add(int64_t count, int64_t bytesEach, const char* part) {
    int64_t bytes = 0;
    if (count < 0 || bytesEach < 0 || __builtin_mul_overflow(count, bytesEach, &bytes) ||
        __builtin_add_overflow(m_total, bytes, &m_total))
        throw InputError(m_what + ": the " + part + " would need more bytes than a 64-bit count holds");
    if (bytes > 0)
        m_parts += (m_parts.empty() ? "" : ", ") + std::string(part) + " " + formatBytes(bytes);
    return *this;
}

void MemoryPlan::check() const {
    const int64_t available = availableMemoryBytes();
    if (available > 0 && m_total > available)
        throw InputError(m_what + " needs " + formatBytes(m_total) + " (" + m_parts + ") but only " +
                         formatBytes(available) + " of memory is available");
}

std::string formatBytes(int64_t bytes) {
    const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    double v = double(bytes);
    int u = 0;
    while (v >= 1024.0 && u < 6) {
        v /= 1024.0;
        ++u;
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", v, units[u]);
    return buf;
}

Volume::Volume(Dims dims) : m_grid(dims) {
    int64_t bytes = 0;
    if (__builtin_mul_overflow(m_grid.voxelCount(), int64_t(sizeof(int16_t)), &bytes))
        throw InputError("volume of " + std::to_string(m_grid.voxelCount()) +
                         " voxels overflows a 64-bit byte count");
    const int64_t available = availableMemoryBytes();
    if (available > 0 && bytes > available)
        throw InputError("volume of " + std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" +
                         std::to_string(dims.z) + " voxels needs " + formatBytes(bytes) +
                         " but only " + formatBytes(available) + " of memory is available");
    // Large volumes are 2 MiB aligned and marked for transparent huge pages:
    // rays cross slices hundreds of KiB apart, and with 4 KiB pages each
    // slice would cost a TLB miss.
    constexpr size_t HugePage = size_t(2) << 20;
    const bool huge = size_t(bytes) >= 16 * HugePage;
    const size_t alignment = huge ? HugePage : 64;
    const size_t rounded = (size_t(bytes) + alignment - 1) / alignment * alignment;
    void* memory = std::aligned_alloc(alignment, rounded);
    if (memory && huge)
        madvise(memory, rounded, MADV_HUGEPAGE);
    m_voxels.reset(static_cast<int16_t*>(memory));
    if (!m_voxels)
        throw InputError("could not allocate " + formatBytes(bytes) + " for the volume");
}

void Volume::FreeVoxels::operator()(int16_t* p) const { std::free(p); }

Vec3 Volume::indexToWorld(Vec3 ijk) const {
    return origin + direction * Vec3{ijk.x * spacing.x, ijk.y * spacing.y, ijk.z * spacing.z};
}

Vec3 Volume::worldToIndex(Vec3 p) const {
    // The direction matrix is orthonormal: its inverse is its transpose.
    const Vec3 local = direction.transposed() * (p - origin);
    return {local.x / spacing.x, local.y / spacing.y, local.z / spacing.z};
}

void Volume::bounds(double out[6]) const {
    const Dims d = dims();
    for (int a = 0; a < 3; ++a) {
        out[2 * a] = 1e300;
        out[2 * a + 1] = -1e300;
    }
    for (int corner = 0; corner < 8; ++corner) {
        const Vec3 ijk{(corner & 1) ? double(d.x - 1) : 0.0, (corner & 2) ? double(d.y - 1) : 0.0,
                       (corner & 4) ? double(d.z - 1) : 0.0};
        const Vec3 p = indexToWorld(ijk);
        for (int a = 0; a < 3; ++a) {
            out[2 * a] = std::min(out[2 * a], p[a]);
            out[2 * a + 1] = std::max(out[2 * a + 1], p[a]);
        }
    }
}

double Volume::voxelDiagonal() const { return norm(spacing); }

} // namespace fovea
