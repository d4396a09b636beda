#include "Volume.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <cstdlib>
#include <new>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>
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

// A field of /proc/meminfo in bytes (0 when absent).
int64_t meminfoBytes(const std::string& field) {
    std::ifstream meminfo("/proc/meminfo");
    std::string key;
    int64_t kib = 0;
    std::string unit;
    while (meminfo >> key >> kib >> unit) {
        if (key == field)
            return kib * 1024;
    }
    return 0;
}

} // namespace

int64_t availableMemoryBytes() {
    const int64_t available = meminfoBytes("MemAvailable:");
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

namespace {

std::mutex policyMutex;
VoxelStoragePolicy& policyStore() {
    static VoxelStoragePolicy policy;
    return policy;
}

} // namespace

void setVoxelStoragePolicy(VoxelStoragePolicy policy) {
    const std::lock_guard lock(policyMutex);
    policyStore() = std::move(policy);
}

VoxelStoragePolicy voxelStoragePolicy() {
    const std::lock_guard lock(policyMutex);
    return policyStore();
}

bool voxelsGoToDisk(int64_t voxelCount) {
    const VoxelStoragePolicy p = voxelStoragePolicy();
    int64_t bytes = 0;
    return p.memoryBudgetBytes > 0 && !p.folder.empty() &&
           !__builtin_mul_overflow(voxelCount, int64_t(sizeof(int16_t)), &bytes) && bytes > p.memoryBudgetBytes;
}

int64_t defaultMemoryBudgetBytes() {
    return std::max(availableMemoryBytes() - meminfoBytes("MemTotal:") / 4, int64_t(256) << 20);
}

// A file of the policy's folder, unlinked as soon as it is made (nothing is
// left behind, whatever ends the process), its blocks reserved up front (a
// full disk is an error here, not a SIGBUS at the thousandth slice).
void Volume::mapScratchFile(int64_t bytes) {
    const std::string folder = voxelStoragePolicy().folder;
    struct statvfs fs {};
    if (::statvfs(folder.c_str(), &fs) != 0)
        throw InputError("the folder for volumes larger than memory, " + folder + ", cannot be used: " +
                         std::strerror(errno));
    const int64_t free = int64_t(fs.f_bavail) * int64_t(fs.f_frsize);
    if (bytes > free)
        throw InputError("volume of " + formatBytes(bytes) + " exceeds the memory budget and needs that much disk in " +
                         folder + ", which has " + formatBytes(free) + " free");
    std::string name = folder + "/fovea-voxels-XXXXXX";
    const int fd = ::mkstemp(name.data());
    if (fd < 0)
        throw InputError("cannot create a file for the volume in " + folder + ": " + std::strerror(errno));
    ::unlink(name.c_str());
    const int reserved = ::posix_fallocate(fd, 0, off_t(bytes));
    void* memory = reserved == 0 ? ::mmap(nullptr, size_t(bytes), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0) : MAP_FAILED;
    ::close(fd);
    if (memory == MAP_FAILED)
        throw InputError("cannot reserve " + formatBytes(bytes) + " in " + folder + " for the volume: " +
                         std::strerror(reserved != 0 ? reserved : errno));
    m_voxels = std::unique_ptr<int16_t[], FreeVoxels>(static_cast<int16_t*>(memory), FreeVoxels{size_t(bytes)});
}

void Volume::releaseResidentPages(int64_t z0, int64_t z1) const {
    if (!onDisk())
        return;
    const int64_t slice = m_grid.dims().x * m_grid.dims().y * int64_t(sizeof(int16_t));
    z1 = z1 < 0 ? m_grid.dims().z : std::min(z1, m_grid.dims().z);
    if (z0 >= z1)
        return;
    const int64_t page = ::sysconf(_SC_PAGESIZE);
    const auto base = reinterpret_cast<uintptr_t>(m_voxels.get());
    // Whole pages inside the slices only: a neighbour's page is left alone.
    const uintptr_t from = (base + uintptr_t(z0 * slice) + uintptr_t(page) - 1) / uintptr_t(page) * uintptr_t(page);
    const uintptr_t to = (base + uintptr_t(z1 * slice)) / uintptr_t(page) * uintptr_t(page);
    if (to > from)
        ::madvise(reinterpret_cast<void*>(from), to - from, MADV_DONTNEED);
}

Volume::Volume(Dims dims) : m_grid(dims) {
    int64_t bytes = 0;
    if (__builtin_mul_overflow(m_grid.voxelCount(), int64_t(sizeof(int16_t)), &bytes))
        throw InputError("volume of " + std::to_string(m_grid.voxelCount()) +
                         " voxels overflows a 64-bit byte count");
    if (voxelsGoToDisk(m_grid.voxelCount())) {
        mapScratchFile(bytes);
        return;
    }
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

Volume Volume::adoptMapping(Dims dims, int16_t* voxels, size_t mappedBytes) {
    Volume v;
    v.m_grid = VoxelGrid(dims);
    v.m_voxels = std::unique_ptr<int16_t[], FreeVoxels>(voxels, FreeVoxels{mappedBytes});
    return v;
}

void VoxelRelease::operator()(int16_t* p) const {
    if (mappedBytes > 0)
        ::munmap(p, mappedBytes);
    else
        std::free(p);
}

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
