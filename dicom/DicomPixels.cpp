#include "DicomPixels.h"

#include "DicomJpeg2000.h"
#include "RegularFile.h"

#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcpixel.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace fovea {
namespace {

// Stored values round-trip exactly when the map gives them back within this.
constexpr double ExactTolerance = 1e-6;
constexpr Uint32 LazyReadLimit = 4096;

bool isPadding(int32_t v, const ValueConversion& c) {
    if (!c.paddingValue)
        return false;
    if (!c.paddingLimit)
        return v == *c.paddingValue;
    return v >= std::min(*c.paddingValue, *c.paddingLimit) && v <= std::max(*c.paddingValue, *c.paddingLimit);
}

} // namespace

int32_t storedValueOfWord(uint32_t word, const PixelLayout& l) {
    const int shift = l.highBit + 1 - l.bitsStored;
    const uint32_t mask = (uint32_t(1) << l.bitsStored) - 1;
    const uint32_t bits = (word >> shift) & mask;
    if (l.isSigned && (bits >> (l.bitsStored - 1)) != 0)
        return int32_t(bits) - (int32_t(1) << l.bitsStored);
    return int32_t(bits);
}

std::pair<int32_t, int32_t> storedRange(const PixelLayout& l) {
    if (l.isSigned)
        return {-(int32_t(1) << (l.bitsStored - 1)), (int32_t(1) << (l.bitsStored - 1)) - 1};
    return {0, (int32_t(1) << l.bitsStored) - 1};
}

PixelLut::PixelLut(const PixelLayout& layout, const ValueConversion& c) { assign(layout, c); }

void PixelLut::assign(const PixelLayout& layout, const ValueConversion& c) {
    m_allExact = true;
    m_identity = true;
    const size_t words = size_t(1) << layout.bitsAllocated;
    m_stored.resize(words);
    m_exact.resize(words);
    m_values.resize(words);
    for (size_t w = 0; w < words; ++w) {
        const int32_t v = storedValueOfWord(uint32_t(w), layout);
        const double value = isPadding(v, c) ? c.paddingTarget : c.rescale.slope * v + c.rescale.intercept;
        const double stored = c.map.toStored(value);
        const double rounded = std::clamp(std::round(stored), -32768.0, 32767.0);
        m_values[w] = value;
        m_stored[w] = int16_t(rounded);
        m_exact[w] = std::abs(rounded - stored) <= ExactTolerance ? 1 : 0;
        m_allExact = m_allExact && m_exact[w];
        m_identity = m_identity && layout.bitsAllocated == 16 && m_exact[w] && m_stored[w] == int16_t(uint16_t(w));
    }
}

FrameDecoder::FrameDecoder() = default;
FrameDecoder::~FrameDecoder() = default;
FrameDecoder::FrameDecoder(FrameDecoder&&) noexcept = default;

namespace {

// Uncompressed little-endian pixel data at a known offset: read it directly,
// without parsing the file a second time.
void readDirect(const DicomFileHeader& file, int frame, void* buffer) {
    const RegularFile opened(file.path);
    if (!opened.ok())
        throw InputError(file.path + ": " + opened.error());
    const int fd = opened.fd();
    const int64_t bytes = file.layout.bytesPerFrame();
    int64_t done = 0;
    while (done < bytes) {
        const ssize_t got = ::pread(fd, static_cast<char*>(buffer) + done, size_t(bytes - done),
                                    off_t(file.pixelDataOffset + frame * bytes + done));
        if (got <= 0)
            break;
        done += got;
    }
    if (done != bytes)
        throw InputError(file.path + ": the file ends inside the pixel data");
}

} // namespace

void FrameDecoder::decode(const DicomFileHeader& header, int frame, void* buffer) {
    if (header.pixelDataOffset >= 0 && gLocalByteOrder == EBO_LittleEndian)
        return readDirect(header, frame, buffer);
    if (isJpeg2000TransferSyntax(header.transferSyntaxUid))
        return decodeJpeg2000Frame(header, frame, buffer);
    const std::string& path = header.path;
    const PixelLayout& layout = header.layout;
    if (!m_file || m_path != path) {
        m_file = std::make_unique<DcmFileFormat>();
        m_path = path;
        const OFCondition status = m_file->loadFile(path.c_str(), EXS_Unknown, EGL_noChange, LazyReadLimit);
        if (status.bad()) {
            m_file.reset();
            throw InputError(path + ": damaged DICOM file (" + status.text() + ")");
        }
    }
    DcmDataset* dataset = m_file->getDataset();
    DcmElement* element = nullptr;
    auto* pixels = dataset->findAndGetElement(DCM_PixelData, element).good() ? dynamic_cast<DcmPixelData*>(element)
                                                                              : nullptr;
    if (!pixels)
        throw InputError(path + ": no pixel data");
    Uint32 startFragment = 0;
    OFString colorModel;
    const OFCondition status = pixels->getUncompressedFrame(dataset, Uint32(frame), startFragment, buffer,
                                                            Uint32(layout.bytesPerFrame()), colorModel);
    if (status.bad())
        throw InputError(path + ": frame " + std::to_string(frame + 1) + " could not be decoded (" + status.text() +
                         ")");
}

} // namespace fovea
