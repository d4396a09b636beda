#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace fovea {

// What a volume file's header says about where its voxel bytes are, read
// before ITK opens anything: ITK would open a FIFO named as data file (and
// block), read /dev/zero, or zero-fill gigabytes a 200-byte header declares.
//
// Header text read: at most HeaderScanBytes. MetaImage stops at the
// ElementDataFile line (which MetaIO requires last), NRRD at the blank line.
// The data file must be a relative path without "..", joined to the
// header's folder, naming a regular file (no FIFO, device or folder);
// LIST and %d-pattern file sets are refused.
inline constexpr int64_t HeaderScanBytes = 64 * 1024;

enum class DataEncoding {
    Raw,
    Text, // MetaImage BinaryData = False, NRRD ascii/text/txt
    Hex,
    Gzip, // also MetaImage CompressedData = True (zlib)
    Bzip2,
};

struct DataLocation {
    std::filesystem::path file; // the file holding the voxel bytes
    int64_t offset = 0;         // bytes before them: attached header, byte skip
    DataEncoding encoding = DataEncoding::Raw;
    int64_t bytesPerVoxel = 0; // on disk, when the header says it (NIfTI); 0: ask the ImageIO
};

// For .mha/.mhd, .nrrd/.nhdr, .nii and .nii.gz; throws InputError (naming
// the file) for a malformed header or a data file that breaks the rules.
DataLocation locateVolumeData(const std::filesystem::path& header);

// Size rules, so that what the header declares is on disk before a byte of
// it is allocated (raw = voxels x bytes per voxel):
//   raw       raw <= bytes on disk after the offset
//   hex       2 x raw <= bytes on disk (two digits a byte)
//   text      2 x voxels - 1 <= bytes on disk (a digit and a separator each)
//   gzip      raw <= GzipMaxRatio x compressed bytes (deflate's limit)
//   bzip2     raw <= Bzip2MaxRatio x compressed bytes
// Throws InputError naming the file, the declared size and what is there.
inline constexpr int64_t GzipMaxRatio = 1032;
// bzip2 can pack one repeated byte far tighter than deflate: a 900 kB block
// after its first run-length pass stands for up to ~46 MB and compresses to
// tens of bytes. 2^21 stays above that; for such files the MemoryPlan, not
// this ratio, is what stops a small file declaring a huge volume.
inline constexpr int64_t Bzip2MaxRatio = int64_t(1) << 21;
void checkDataSize(const DataLocation& where, int64_t voxels, int64_t bytesPerVoxel);

} // namespace fovea
