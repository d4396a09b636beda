#pragma once

#include "DicomHeader.h"
#include "Volume.h"

#include <cstdint>
#include <memory>
#include <vector>

class DcmFileFormat;

namespace fovea {

// How stored values become data values: the modality rescale of one frame,
// padding, and the Volume's value map they are finally stored under.
struct ValueConversion {
    DicomFrame rescale;
    std::optional<int32_t> paddingValue, paddingLimit;
    double paddingTarget = -1000.0; // data value given to padding pixels (air for CT)
    ValueMap map;
};

// The stored value a pixel word holds: bits [highBit-bitsStored+1, highBit],
// sign-extended when PixelRepresentation is 1. Other bits (overlays, junk)
// are masked off.
int32_t storedValueOfWord(uint32_t word, const PixelLayout& layout);
// Smallest and largest stored value the layout can hold.
std::pair<int32_t, int32_t> storedRange(const PixelLayout& layout);

// Maps every possible pixel word (8 or 16 bits) to the int16 the Volume keeps,
// so converting a frame is one table read per pixel.
class PixelLut {
  public:
    PixelLut(const PixelLayout& layout, const ValueConversion& conversion);
    // Builds the table for another conversion in place, reusing its storage.
    void assign(const PixelLayout& layout, const ValueConversion& conversion);
    int16_t operator[](uint32_t word) const { return m_stored[word]; }
    // Whether `word` is kept exactly (else it was rounded or clipped).
    bool exact(uint32_t word) const { return m_exact[word] != 0; }
    double value(uint32_t word) const { return m_values[word]; }
    size_t size() const { return m_stored.size(); }
    // Every possible word is kept exactly: no need to look at which occur.
    bool allExact() const { return m_allExact; }
    // 16-bit words that are already the int16 to keep (signed, no rescale).
    bool isIdentity() const { return m_identity; }

  private:
    bool m_allExact = true, m_identity = true;
    std::vector<int16_t> m_stored;
    std::vector<uint8_t> m_exact;
    std::vector<double> m_values;
};

// Decodes frames of one series' files through DCMTK; one per thread. Keeps
// the last file open (headers in memory, pixel data read on demand), so
// consecutive frames of a multi-frame file do not reload it.
class FrameDecoder {
  public:
    FrameDecoder();
    ~FrameDecoder();
    FrameDecoder(FrameDecoder&&) noexcept;
    // Writes frame `frame` of the file as native-endian pixel words into
    // `buffer` (exactly layout.bytesPerFrame() bytes). Throws InputError.
    void decode(const DicomFileHeader& file, int frame, void* buffer);

  private:
    std::unique_ptr<DcmFileFormat> m_file;
    std::string m_path;
};

} // namespace fovea
