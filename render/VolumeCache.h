#pragma once

// The persistent cache of volumes beyond the memory budget (DESIGN.md
// "Volumes larger than memory"). A loader whose voxels go to disk decodes
// them straight into a slab file of the policy's cache folder, named by the
// volume's key; the next open of the same volume maps that file instead of
// decoding again, once every slab's checksum holds. A file that fails is
// removed, rebuilt, and the loader's warnings say so. Before a build, the
// least recently used files make room, so the cache never fills the disk.

#include "Volume.h"

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace fovea {

class SlabFileBuilder;

enum class CacheUse {
    None,   // in memory, or on disk without a cache folder (a scratch file)
    Built,  // decoded into a new cache file
    Reused, // mapped from the cache file of an earlier open
};
const char* cacheUseName(CacheUse use); // "none", "built", "reused"

// The voxels a loader fills, or finds filled.
class CachedVolume {
  public:
    // `identity` names where the voxels come from, so that any change gives
    // another key: a file with its size and modification time, a series with
    // its files', a phantom with a probe of its voxels. Under the memory
    // budget, or without a cache folder, the volume is an ordinary
    // Volume(geometry.dims). Throws InputError as Volume does, or when the
    // cache file cannot be made, or "loading was cancelled".
    // `progress` hears of the checksum passes over a file beyond the budget
    // (checking a reused one here, sealing a built one in finish()).
    CachedVolume(const std::string& identity, const VolumeGeometry& geometry,
                 const std::atomic<bool>* cancel = nullptr, SliceProgress progress = {});
    ~CachedVolume();
    CachedVolume(const CachedVolume&) = delete;
    CachedVolume& operator=(const CachedVolume&) = delete;

    CacheUse use() const { return m_use; }
    bool reused() const { return m_use == CacheUse::Reused; }
    // The voxels to fill, with the geometry given; a reused one also has the
    // value map its loader found.
    Volume& volume();
    // A reused file's notes (its loader's warnings), or why an earlier file
    // was discarded.
    const std::vector<std::string>& notes() const { return m_notes; }

    // The loader has filled volume(): a cache file being built gets its
    // checksums and `warnings` and is moved into place. Returns the volume.
    Volume finish(const std::vector<std::string>& warnings);

  private:
    bool tryReuse(const std::string& path, const VolumeGeometry& geometry, const std::string& key);
    const std::atomic<bool>* m_cancel = nullptr;
    SliceProgress m_progress;
    CacheUse m_use = CacheUse::None;
    Volume m_volume;
    std::vector<std::string> m_notes;
    std::unique_ptr<SlabFileBuilder> m_builder;
};

// A file's part of an identity: its absolute path, size and modification
// time, so that a file rewritten in place gets another key.
std::string fileIdentity(const std::string& path);

// A cache file, as the folder's housekeeping sees it.
struct CacheFile {
    std::string path;
    int64_t bytes = 0;
    int64_t lastUsedMs = 0; // built or last reused
};
// The files to remove, least recently used first, so that `needed` more
// bytes fit on a disk of `diskBytes` with `freeBytes` free and a tenth of it
// left free (or every file, when even that is not enough).
std::vector<std::string> filesToEvict(std::vector<CacheFile> files, int64_t needed, int64_t freeBytes,
                                      int64_t diskBytes);

// The cache files in the policy's cache folder.
struct CacheFolderUse {
    int files = 0;
    int64_t bytes = 0;
};
CacheFolderUse volumeCacheUse();
// Removes every cache file, and every part file no live process is writing;
// returns what was removed. Volumes open now keep their mapping.
CacheFolderUse removeCachedVolumes();

} // namespace fovea
