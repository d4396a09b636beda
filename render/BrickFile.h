#pragma once

// The bricked cache file of a volume too large for memory (DESIGN.md
// "Volumes larger than memory"): the voxels in bricks of int16, each with
// its CRC-32, after a header with the geometry and the cache key, and the
// loader's notes at the end. Bricks are 32^3 (BrickFileWriter) or slabs of
// whole slices (SlabFileBuilder): a slab file's voxels lie in the order a
// Volume holds them, so the file maps as the volume itself. It is written
// once, to a part file renamed when whole, so a killed conversion leaves
// nothing a later open would trust; a brick that fails its checksum or a
// file of the wrong length is reported, never rendered.

#include "Volume.h"
#include "VoxelWindow.h"

#include <QString>
#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

namespace fovea {

// The cache key of a volume: a digest of where it came from (a file, series
// or phantom spec, with its identity) and of its geometry. A series that
// changes, or the same voxels with another geometry, get another key.
QString brickCacheKey(const QString& identity, const VolumeGeometry& geometry);

// A brick file that could not be mapped (address space, memory limits): the
// file itself may be whole.
class BrickFileMapError : public InputError {
  public:
    using InputError::InputError;
};

// Writes a brick file from whole z-slices given in order. Nothing is visible
// under `path` until finish(); destroying an unfinished writer removes its
// part file.
class BrickFileWriter {
  public:
    static constexpr int BrickSide = 32;
    // Throws InputError when the part file cannot be created.
    BrickFileWriter(const QString& path, const VolumeGeometry& geometry, const QString& key);
    ~BrickFileWriter();
    BrickFileWriter(const BrickFileWriter&) = delete;
    BrickFileWriter& operator=(const BrickFileWriter&) = delete;

    // `count` slices from z0 (the next ones), dims.x * dims.y voxels each.
    // Throws InputError on a write error.
    void addSlices(int64_t z0, int64_t count, const int16_t* voxels);
    // Every slice given: the checksums and header are written and the file
    // renamed into place. Throws InputError when slices are missing.
    void finish();

  private:
    void writeSlab();
    struct File;
    std::unique_ptr<File> m_file;
    VolumeGeometry m_geometry;
    QString m_path, m_key;
    std::vector<int16_t> m_slab; // BrickSide slices being gathered
    std::vector<uint32_t> m_checksums;
    int64_t m_nextSlice = 0, m_slabSlices = 0, m_slabIndex = 0;
    bool m_finished = false;
};

// Builds a slab file in place: the part file is sized and mapped as the
// volume a loader fills, then finish() checksums it and moves it into place.
// Destroying an unfinished builder removes its part file.
class SlabFileBuilder {
  public:
    // Slices per slab for slices of `sliceBytes`: 32, fewer for huge slices.
    static int64_t slabSlices(int64_t sliceBytes);
    // Throws InputError when the part file cannot be created or the disk
    // lacks room (naming the folder and what it has free).
    SlabFileBuilder(const QString& path, const QString& partPath, const VolumeGeometry& geometry,
                    const QString& key);
    ~SlabFileBuilder();
    SlabFileBuilder(const SlabFileBuilder&) = delete;
    SlabFileBuilder& operator=(const SlabFileBuilder&) = delete;

    // The voxels to fill (zeros at first), geometry set from the builder's.
    Volume& volume() { return m_volume; }
    // Checksums the slabs (the volume's value map is what the header keeps),
    // writes `notes` after them, syncs and renames the part file into place;
    // returns the volume, still mapped. False when `cancel` turned true
    // (the part file is then removed). Throws InputError on a write error.
    bool finish(const std::vector<std::string>& notes, const std::atomic<bool>* cancel = nullptr,
                const SliceProgress& progress = {});
    Volume takeVolume() { return std::move(m_volume); }

  private:
    int m_fd = -1;
    QString m_path, m_part, m_key;
    int64_t m_slab = 0, m_dataOffset = 0;
    Volume m_volume;
    bool m_finished = false;
};

// Converts an in-memory volume (the loader's, or a test's), slab by slab.
// Returns false, leaving nothing, when `cancel` became true.
bool writeBrickFile(const QString& path, const Volume& volume, const QString& key,
                    const std::atomic<bool>* cancel = nullptr);

// An open brick file: the geometry from its header and the voxels of any box
// on request, checksums verified as the bricks are read.
class BrickFile {
  public:
    // Throws InputError when the file is missing, is not a brick file, is of
    // another version or key (an empty `expectedKey` accepts any), is
    // truncated or longer than its header says, or its header is corrupted.
    static std::shared_ptr<const BrickFile> open(const QString& path,
                                                 const QString& expectedKey = {});
    ~BrickFile();

    const VolumeGeometry& geometry() const { return m_geometry; }
    const QString& key() const { return m_key; }
    int64_t brickCount() const { return int64_t(m_checksums.size()); }
    // Voxels per brick along an axis.
    int64_t brickSide(int axis) const { return m_brick[axis]; }
    // What the loader noted when it built the file (its warnings).
    const std::vector<std::string>& notes() const { return m_notes; }
    // Whether the bricks are slabs of whole slices (a SlabFileBuilder's).
    bool isSlabFile() const;

    // A slab file's voxels as a volume, mapped read-only (nothing may write
    // to it), every slab's checksum verified (a slab at a time, each let go
    // of once read). Throws InputError naming a corrupted slab, or for a
    // brick file that is not a slab file, BrickFileMapError when it cannot
    // be mapped; returns an empty volume when `cancel` turned true.
    Volume mapVolume(const std::atomic<bool>* cancel = nullptr, const SliceProgress& progress = {}) const;

    // The voxels of `box` into `out` (box.voxelCount() of them, x fastest).
    // Throws InputError naming the brick when one fails its checksum or
    // cannot be read. Safe to call from several threads at once.
    void read(const IndexBox& box, int16_t* out) const;

  private:
    BrickFile() = default;
    int m_fd = -1;
    VolumeGeometry m_geometry;
    QString m_path, m_key;
    int64_t m_brick[3] = {0, 0, 0};  // voxels per brick
    int64_t m_bricks[3] = {0, 0, 0}; // bricks along each axis
    std::vector<std::string> m_notes;
    int64_t m_dataOffset = 0;
    std::vector<uint32_t> m_checksums;
};

} // namespace fovea
