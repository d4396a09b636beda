#include "DicomPrefix.h"

#include "DicomFileChecks.h"
#include "RegularFile.h"

#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcistrmb.h>
#include <dcmtk/dcmdata/dcistrmf.h>
#include <dcmtk/dcmdata/dcxfer.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <vector>

namespace fovea {
namespace {

// Most headers fit the first read; a bigger one (an enhanced multi-frame
// header, a private blob) grows the prefix up to what the whole-file nesting
// check would have looked at.
constexpr size_t FirstPrefixBytes = size_t(16) << 10;
constexpr size_t MaxPrefixBytes = size_t(64) << 20;

// Parses the prefix from memory, but leaves values longer than the read
// limit in the file, to be loaded from there on demand, as DCMTK's own file
// stream does (a buffer stream would allocate them whole, at any declared
// length).
class PrefixStream : public DcmInputBufferStream {
  public:
    explicit PrefixStream(const std::string& path) : m_path(path) {}
    DcmInputStreamFactory* newFactory() const override {
        return new DcmInputFileStreamFactory(OFFilename(m_path.c_str()), tell());
    }
    // Deflated data: stream positions would not be file offsets. The long way.
    OFCondition installCompressionFilter(E_StreamCompression) override { return EC_UnsupportedEncoding; }

  private:
    std::string m_path;
};

enum class Parse { Done, NeedMore, Failed };

// DCMTK reads up to the first top-level tag >= PixelData, consuming that
// element's tag and length; `valueOffset` is where its value starts.
Parse parsePrefix(const std::string& path, const std::vector<unsigned char>& bytes, bool whole,
                  DcmFileFormat& file, int64_t& valueOffset) {
    PrefixStream stream(path);
    stream.setBuffer(bytes.data(), offile_off_t(bytes.size()));
    if (whole)
        stream.setEos();
    file.transferInit();
    const OFCondition status = file.readUntilTag(stream, EXS_Unknown, EGL_noChange, HeaderReadLimit, DCM_PixelData);
    file.transferEnd();
    valueOffset = int64_t(stream.tell());
    stream.releaseBuffer();
    if (status == EC_StreamNotifyClient)
        return whole ? Parse::Failed : Parse::NeedMore;
    return status.good() ? Parse::Done : Parse::Failed;
}

uint32_t littleEndian32(const unsigned char* b) {
    return uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24;
}

// The bytes before `valueOffset` must be a PixelData element header (OB or
// OW when explicit) of defined length: then that is where DCMTK stopped.
std::optional<int64_t> pixelDataLength(const std::vector<unsigned char>& bytes, int64_t valueOffset,
                                       bool explicitVr) {
    const int64_t headerBytes = explicitVr ? 12 : 8;
    if (valueOffset < headerBytes || valueOffset > int64_t(bytes.size()))
        return std::nullopt;
    const unsigned char* h = bytes.data() + (valueOffset - headerBytes);
    if (h[0] != 0xE0 || h[1] != 0x7F || h[2] != 0x10 || h[3] != 0x00)
        return std::nullopt;
    if (explicitVr && !(h[4] == 'O' && (h[5] == 'B' || h[5] == 'W') && h[6] == 0 && h[7] == 0))
        return std::nullopt;
    const uint32_t length = littleEndian32(bytes.data() + valueOffset - 4);
    if (length == 0xFFFFFFFF) // encapsulated
        return std::nullopt;
    return int64_t(length);
}

bool readUpTo(int fd, std::vector<unsigned char>& bytes, size_t target) {
    size_t done = bytes.size();
    bytes.resize(target);
    while (done < target) {
        const ssize_t got = ::pread(fd, bytes.data() + done, target - done, off_t(done));
        if (got <= 0)
            return false;
        done += size_t(got);
    }
    return true;
}

std::optional<PrefixHeader> located(std::unique_ptr<DcmFileFormat> file, const std::vector<unsigned char>& bytes,
                                    int64_t valueOffset, int64_t fileSize) {
    const DcmXfer xfer(file->getDataset()->getOriginalXfer());
    if (xfer.isEncapsulated() || xfer.getByteOrder() != EBO_LittleEndian || gLocalByteOrder != EBO_LittleEndian ||
        xfer.getXfer() == EXS_DeflatedLittleEndianExplicit)
        return std::nullopt;
    const auto length = pixelDataLength(bytes, valueOffset, xfer.isExplicitVR());
    if (!length || valueOffset + *length != fileSize)
        return std::nullopt;
    PrefixHeader h;
    h.file = std::move(file);
    h.pixelDataOffset = valueOffset;
    h.pixelDataLength = *length;
    return h;
}

} // namespace

PrefixHeader::PrefixHeader() = default;
PrefixHeader::PrefixHeader(PrefixHeader&&) noexcept = default;
PrefixHeader::~PrefixHeader() = default;

std::optional<PrefixHeader> parseHeaderPrefix(const std::string& path) {
    const RegularFile fd(path);
    if (!fd.ok() || fd.size() <= 0)
        return std::nullopt;
    // Start reading the whole file now, so that (from a cold cache) the disk
    // reads of the pixel data overlap the header scan of the files after it.
    ::posix_fadvise(fd.fd(), 0, 0, POSIX_FADV_WILLNEED);
    const auto fileSize = int64_t(fd.size());
    std::vector<unsigned char> bytes;
    for (size_t want = FirstPrefixBytes;; want *= 8) {
        if (!readUpTo(fd.fd(), bytes, size_t(std::min(fileSize, int64_t(want)))))
            return std::nullopt;
        const bool whole = int64_t(bytes.size()) == fileSize;
        // What DCMTK may parse is checked first: it can only parse these bytes.
        if (!sniffBytes(bytes.data(), bytes.size()).empty())
            return std::nullopt;
        auto file = std::make_unique<DcmFileFormat>();
        int64_t valueOffset = 0;
        switch (parsePrefix(path, bytes, whole, *file, valueOffset)) {
        case Parse::Done: return located(std::move(file), bytes, valueOffset, fileSize);
        case Parse::Failed: return std::nullopt;
        case Parse::NeedMore:
            if (whole || want >= MaxPrefixBytes)
                return std::nullopt;
            break;
        }
    }
}

std::optional<int64_t> pixelDataValueOffset(const std::string& path) {
    DcmInputFileStream stream(OFFilename(path.c_str()));
    if (stream.status().bad())
        return std::nullopt;
    DcmFileFormat file;
    file.transferInit();
    const OFCondition status = file.readUntilTag(stream, EXS_Unknown, EGL_noChange, HeaderReadLimit, DCM_PixelData);
    file.transferEnd();
    if (status.bad() || file.getDataset()->getOriginalXfer() == EXS_DeflatedLittleEndianExplicit)
        return std::nullopt;
    return int64_t(stream.tell());
}

} // namespace fovea
