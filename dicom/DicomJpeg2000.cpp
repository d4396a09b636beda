#include "DicomJpeg2000.h"

#include "Volume.h"

#include <gdcmBoxRegion.h>
#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageReader.h>
#include <gdcmImageRegionReader.h>
#include <gdcmImageWriter.h>
#include <gdcmTrace.h>

#include <algorithm>
#include <mutex>

namespace fovea {

bool isJpeg2000TransferSyntax(const std::string& uid) {
    return uid == "1.2.840.10008.1.2.4.90" || uid == "1.2.840.10008.1.2.4.91";
}

namespace {

// GDCM prints its own warnings to stderr; the loader reports problems itself.
void quietGdcm() {
    static std::once_flag once;
    std::call_once(once, [] {
        gdcm::Trace::SetWarning(false);
        gdcm::Trace::SetError(false);
        gdcm::Trace::SetDebug(false);
    });
}

} // namespace

std::optional<Jpeg2000Size> readJpeg2000Size(const uint8_t* bytes, size_t size) {
    // SOC then SIZ open every code stream; a JP2 wrapper puts boxes before them.
    constexpr size_t SearchBytes = 4096;
    const size_t limit = std::min(size, SearchBytes);
    size_t at = 0;
    while (at + 4 <= limit && !(bytes[at] == 0xFF && bytes[at + 1] == 0x4F && bytes[at + 2] == 0xFF && bytes[at + 3] == 0x51))
        ++at;
    if (at + 4 > limit)
        return std::nullopt;
    const uint8_t* p = bytes + at + 4;
    const size_t left = size - at - 4;
    auto u16 = [&](size_t o) { return uint32_t(p[o]) << 8 | p[o + 1]; };
    auto u32 = [&](size_t o) { return u16(o) << 16 | u16(o + 2); };
    Jpeg2000Size s;
    constexpr size_t FixedBytes = 38; // Lsiz up to Csiz
    if (left < FixedBytes) {
        s.valid = false;
        return s;
    }
    const uint32_t length = u16(0), components = u16(36);
    if (length != FixedBytes + 3 * components || left < length || components == 0) {
        s.valid = false;
        return s;
    }
    const int64_t xsiz = u32(4), ysiz = u32(8), xo = u32(12), yo = u32(16), xt = u32(20), yt = u32(24);
    s.width = xsiz - xo;
    s.height = ysiz - yo;
    s.components = int(components);
    s.valid = s.width > 0 && s.height > 0 && xt > 0 && yt > 0;
    for (uint32_t c = 0; c < components; ++c) {
        const size_t o = FixedBytes + 3 * c;
        s.maxPrecision = std::max(s.maxPrecision, (p[o] & 0x7F) + 1);
        s.subsampled = s.subsampled || p[o + 1] != 1 || p[o + 2] != 1;
    }
    return s;
}

void decodeJpeg2000Frame(const DicomFileHeader& file, int frame, void* buffer) {
    quietGdcm();
    gdcm::ImageRegionReader reader;
    reader.SetFileName(file.path.c_str());
    if (!reader.ReadInformation())
        throw InputError(file.path + ": GDCM cannot read the JPEG 2000 image");
    gdcm::BoxRegion box;
    box.SetDomain(0, unsigned(file.layout.columns - 1), 0, unsigned(file.layout.rows - 1), unsigned(frame),
                  unsigned(frame));
    reader.SetRegion(box);
    const size_t length = reader.ComputeBufferLength();
    if (length != size_t(file.layout.bytesPerFrame()))
        throw InputError(file.path + ": JPEG 2000 frame of " + std::to_string(length) + " bytes where " +
                         std::to_string(file.layout.bytesPerFrame()) + " were expected");
    if (!reader.ReadIntoBuffer(static_cast<char*>(buffer), length))
        throw InputError(file.path + ": JPEG 2000 frame " + std::to_string(frame + 1) + " could not be decoded");
}

void recompressAsJpeg2000(const std::string& path) {
    quietGdcm();
    gdcm::ImageReader reader;
    reader.SetFileName(path.c_str());
    if (!reader.Read())
        throw InputError(path + ": GDCM cannot read the file to recompress");
    gdcm::ImageChangeTransferSyntax change;
    change.SetTransferSyntax(gdcm::TransferSyntax::JPEG2000Lossless);
    change.SetInput(reader.GetImage());
    if (!change.Change())
        throw InputError(path + ": GDCM cannot encode JPEG 2000");
    gdcm::ImageWriter writer;
    writer.SetFileName(path.c_str());
    writer.SetFile(reader.GetFile());
    writer.SetImage(change.GetOutput());
    if (!writer.Write())
        throw InputError(path + ": cannot write the JPEG 2000 file");
}

} // namespace fovea
