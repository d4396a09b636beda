#pragma once

#include "Vec3.h"

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

namespace fovea {

// Thrown for input the program refuses (sizes that overflow or do not fit,
// malformed files). The message is one line meant for the user.
class InputError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

struct Dims {
    int64_t x = 0, y = 0, z = 0;

    friend constexpr bool operator==(Dims a, Dims b) = default;
    int64_t operator[](int axis) const { return axis == 0 ? x : (axis == 1 ? y : z); }
};

// Index arithmetic of a voxel grid, x fastest, always in 64 bits.
class VoxelGrid {
  public:
    VoxelGrid() = default;
    // Throws InputError when a dimension is < 1 or the voxel count overflows.
    explicit VoxelGrid(Dims dims);

    Dims dims() const { return m_dims; }
    int64_t voxelCount() const { return m_count; }
    int64_t index(int64_t i, int64_t j, int64_t k) const { return i + m_dims.x * (j + m_dims.y * k); }

  private:
    Dims m_dims;
    int64_t m_count = 0;
};

// Stored values map to data values (HU for CT) by value = scale * stored + offset.
struct ValueMap {
    double scale = 1.0;
    double offset = 0.0;

    double toValue(double stored) const { return scale * stored + offset; }
    double toStored(double value) const { return (value - offset) / scale; }
    friend bool operator==(ValueMap, ValueMap) = default;
};

// Bytes of system memory the process may still allocate (MemAvailable,
// capped by setMemoryLimitBytes), or 0 if unknown.
int64_t availableMemoryBytes();
// Caps what availableMemoryBytes reports (0: no cap). Fuzz targets and tests
// use it to hold a loader to a small budget; FOVEA_MEMORY_LIMIT_MIB in the
// environment sets it at start-up too.
void setMemoryLimitBytes(int64_t bytes);

// Where voxels beyond the memory budget live (DESIGN.md "Volumes larger
// than memory"): a volume whose voxels exceed `memoryBudgetBytes` (> 0) is
// backed by a file in `folder`, created for it, unlinked at once and mapped
// shared, so the kernel pages it to that file instead of the process holding
// it; everything that reads voxels reads them as before.
// A loader that knows where its voxels come from keeps them instead in a
// cache file of `cacheFolder` (VolumeCache.h), reused on the next open.
struct VoxelStoragePolicy {
    int64_t memoryBudgetBytes = 0; // 0: every volume in memory
    std::string folder;            // the scratch files' folder
    std::string cacheFolder;       // the volume cache's folder; empty: none
};
void setVoxelStoragePolicy(VoxelStoragePolicy policy);
VoxelStoragePolicy voxelStoragePolicy();
// Whether a volume of `voxelCount` int16 voxels goes to disk under the policy.
bool voxelsGoToDisk(int64_t voxelCount);
// The budget that leaves the machine a quarter of its RAM free: what is
// available now less 25 % of the total (at least 256 MiB).
int64_t defaultMemoryBudgetBytes();

// Every buffer a loader will make, added up before the first byte is
// touched: `what` names the load in the error. Throws InputError when the
// sum overflows or exceeds availableMemoryBytes().
class MemoryPlan {
  public:
    explicit MemoryPlan(std::string what) : m_what(std::move(what)) {}
    // Adds count x bytesEach (both >= 0); throws on overflow.
    MemoryPlan& add(int64_t count, int64_t bytesEach, const char* part);
    int64_t total() const { return m_total; }
    // Throws InputError naming the total and what is available.
    void check() const;

  private:
    std::string m_what;
    std::string m_parts;
    int64_t m_total = 0;
};

// Where a grid of voxels lies and what its stored values mean, without the
// voxels (a context volume streamed to the GPU has no CPU copy).
struct VolumeGeometry {
    Dims dims;
    Vec3 spacing{1, 1, 1};
    Vec3 origin{0, 0, 0};
    Mat3 direction;
    ValueMap valueMap;
};

// How a Volume lets go of its voxels: free() them, or unmap a file mapping.
struct VoxelRelease {
    size_t mappedBytes = 0; // > 0: a file mapping of that length
    void operator()(int16_t* p) const;
};

// The one full-resolution copy of the voxels: int16, x fastest, with geometry
// in DICOM LPS millimetres (voxel (i,j,k) at origin + D * (i*sx, j*sy, k*sz)).
class Volume {
  public:
    Volume() = default;
    // Allocates uninitialised voxels (zeros when on disk). Throws InputError,
    // naming the sizes, when the size overflows or the voxels fit neither in
    // the memory available nor, beyond the budget, in the policy's folder.
    explicit Volume(Dims dims);
    // Takes over a file mapping (mmap) of `mappedBytes` whose first bytes are
    // the voxels of `dims`, x fastest; it is unmapped with the volume.
    static Volume adoptMapping(Dims dims, int16_t* voxels, size_t mappedBytes);

    Dims dims() const { return m_grid.dims(); }
    const VoxelGrid& grid() const { return m_grid; }
    int64_t voxelCount() const { return m_grid.voxelCount(); }
    int64_t byteCount() const { return m_grid.voxelCount() * int64_t(sizeof(int16_t)); }
    bool isEmpty() const { return m_grid.voxelCount() == 0; }

    // The slices a pass over a volume on disk reads before it lets them go.
    static constexpr int64_t ReleaseSlabSlices = 32;
    // Whether the voxels are a file mapping (VoxelStoragePolicy).
    bool onDisk() const { return m_voxels.get_deleter().mappedBytes > 0; }
    // Lets go of the voxels' pages in slices z0 .. z1 - 1 (all by default)
    // that the process holds, for a volume on disk: they stay in the file and
    // the page cache, and come back on the next read. No effect in memory.
    void releaseResidentPages(int64_t z0 = 0, int64_t z1 = -1) const;

    int16_t* data() { return m_voxels.get(); }
    const int16_t* data() const { return m_voxels.get(); }
    int16_t at(int64_t i, int64_t j, int64_t k) const { return m_voxels[size_t(m_grid.index(i, j, k))]; }

    Vec3 spacing{1, 1, 1};
    Vec3 origin{0, 0, 0};
    Mat3 direction;
    ValueMap valueMap;

    VolumeGeometry geometry() const { return {dims(), spacing, origin, direction, valueMap}; }

    // Patient-space point of a (continuous) voxel index.
    Vec3 indexToWorld(Vec3 ijk) const;
    Vec3 worldToIndex(Vec3 p) const;
    // Axis-aligned patient-space bounds of the voxel-centre box: x0,x1,y0,y1,z0,z1.
    void bounds(double out[6]) const;
    // Length of the voxel diagonal, the default sample distance.
    double voxelDiagonal() const;

  private:
    using FreeVoxels = VoxelRelease;
    void mapScratchFile(int64_t bytes);
    VoxelGrid m_grid;
    std::unique_ptr<int16_t[], FreeVoxels> m_voxels;
};

// Slices done of a long pass over a volume (decoding, generating, checking),
// for a progress bar; called from the pass's threads, so it must be
// thread-safe.
using SliceProgress = std::function<void(int64_t slicesDone, int64_t sliceCount)>;

// Human-readable byte count ("1.2 GiB").
std::string formatBytes(int64_t bytes);

} // namespace fovea
