#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

class DcmFileFormat;

namespace fovea {

// Values longer than this stay on disk during a header scan; pixel data and
// big private blobs are never read there.
inline constexpr uint32_t HeaderReadLimit = 4096;

// A file whose uncompressed little-endian pixel data ends it, parsed by DCMTK
// from the bytes before its pixel data alone.
struct PrefixHeader {
    std::unique_ptr<DcmFileFormat> file; // everything up to, not including, PixelData
    int64_t pixelDataOffset = 0;         // file offset of the PixelData value
    int64_t pixelDataLength = 0;         // its declared length, which reaches the end of the file
    PrefixHeader();
    PrefixHeader(PrefixHeader&&) noexcept;
    ~PrefixHeader();
};

// The fast header read: the file's first bytes (more when the header needs
// them), checked like sniffBytes, then parsed by DCMTK up to the top-level
// PixelData element only, so that neither the checks nor DCMTK read the
// pixel data. Empty whenever that is not the whole story (compressed,
// big-endian or deflated data, anything after the pixel data, any error or
// doubt): the caller then reads the whole file, which also names the reason.
std::optional<PrefixHeader> parseHeaderPrefix(const std::string& path);

// Where the value of the top-level PixelData element starts in the file, as
// DCMTK finds it by parsing every element before it (never by looking for
// bytes that resemble its tag). Empty for a deflated file, whose stream
// positions are not file offsets, or when DCMTK cannot get that far.
std::optional<int64_t> pixelDataValueOffset(const std::string& path);

} // namespace fovea
