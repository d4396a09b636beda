#include "DicomFileChecks.h"

#include <dcmtk/dcmdata/dcxfer.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>

namespace fovea {
namespace {

// DCMTK parses nested sequences recursively without a depth limit, so a
// crafted file overflows the stack. Undefined-length items (the only way to
// nest without sizes adding up) are counted from their byte patterns, in
// both byte orders, before DCMTK sees the file; real data nests a few levels.
constexpr int MaxItemNesting = 32;
constexpr int64_t NestingScanLimit = int64_t(64) << 20;

// Counts undefined-length item starts and item delimiters at positions
// [3, n - 5) of `b`, carrying `depth` on; sets `reason` once too deep.
void countNesting(const unsigned char* b, size_t n, int& depth, std::string& reason) {
    for (size_t p = 3; p + 5 < n && reason.empty(); ++p) {
        const auto* hit = static_cast<const unsigned char*>(std::memchr(b + p, 0xE0, n - 5 - p));
        if (!hit)
            break;
        p = size_t(hit - b);
        const bool undefinedLe = b[p + 1] == 0xFF && b[p + 2] == 0xFF && b[p + 3] == 0xFF && b[p + 4] == 0xFF;
        const bool undefinedBe = b[p + 2] == 0xFF && b[p + 3] == 0xFF && b[p + 4] == 0xFF && b[p + 5] == 0xFF;
        const bool le = b[p - 3] == 0xFE && b[p - 2] == 0xFF, be = b[p - 2] == 0xFF && b[p - 1] == 0xFE;
        if ((le && b[p - 1] == 0x00 && undefinedLe) || (be && b[p + 1] == 0x00 && undefinedBe))
            ++depth;
        else if ((le && b[p - 1] == 0x0D) || (be && b[p + 1] == 0x0D))
            depth = std::max(depth - 1, 0);
        if (depth > MaxItemNesting)
            reason = "sequences nested deeper than " + std::to_string(MaxItemNesting) + " levels";
    }
}

// One pass over the file, read in chunks into a per-thread buffer (patterns
// may straddle chunks, so the last bytes of each are carried over).
std::string checkNesting(const std::string& path) {
    constexpr size_t Chunk = size_t(1) << 20, Carry = 8;
    thread_local const std::unique_ptr<unsigned char[]> buffer(new unsigned char[Chunk + Carry]);
    unsigned char* b = buffer.get();
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return "cannot be read";
    int depth = 0;
    int64_t scanned = 0;
    size_t carried = 0;
    std::string reason;
    while (reason.empty() && scanned < NestingScanLimit) {
        const ssize_t got = ::read(fd, b + carried, Chunk);
        if (got <= 0)
            break;
        scanned += got;
        const size_t n = carried + size_t(got);
        countNesting(b, n, depth, reason);
        // Keep the tail for patterns across the boundary; positions p < 3 of
        // the next chunk are never tested, so nothing is counted twice.
        carried = std::min(n, Carry);
        std::memmove(b, b + n - carried, carried);
    }
    ::close(fd);
    return reason;
}

bool looksLikeDicom(const unsigned char* head, size_t got) {
    const bool dicm = got >= 132 && head[128] == 'D' && head[129] == 'I' && head[130] == 'C' && head[131] == 'M';
    // Preamble-less datasets start with a group 0x0008 element (either byte order).
    const bool bare = got >= 8 && ((head[0] == 0x08 && head[1] == 0x00) || (head[0] == 0x00 && head[1] == 0x08));
    return dicm || bare;
}

} // namespace

// Cheap first look so that arbitrary files are never handed to the parser
// as a preamble-less ACR-NEMA stream (which accepts almost any bytes).
std::string sniffFile(const std::string& path) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec)
        return "cannot be read";
    if (size == 0)
        return "empty file";
    std::ifstream in(path, std::ios::binary);
    unsigned char head[132] = {};
    in.read(reinterpret_cast<char*>(head), sizeof head);
    if (!looksLikeDicom(head, size_t(in.gcount())))
        return "not a DICOM file (no DICM marker)";
    return checkNesting(path);
}

std::string sniffBytes(const unsigned char* bytes, size_t size) {
    if (size == 0)
        return "empty file";
    if (!looksLikeDicom(bytes, size))
        return "not a DICOM file (no DICM marker)";
    int depth = 0;
    std::string reason;
    countNesting(bytes, size, depth, reason);
    return reason;
}

// Most files end with their pixel data; where the bytes before the value are
// exactly the PixelData element header with this length, the value's offset
// is known and the decoder may read it without DCMTK.
int64_t trailingPixelDataOffset(const std::string& path, const DcmXfer& xfer, int64_t length) {
    if (xfer.isEncapsulated() || xfer.getByteOrder() != EBO_LittleEndian ||
        xfer.getXfer() == EXS_DeflatedLittleEndianExplicit)
        return -1;
    std::error_code ec;
    const auto size = int64_t(std::filesystem::file_size(path, ec));
    const int64_t headerBytes = xfer.isExplicitVR() ? 12 : 8;
    const int64_t offset = size - length;
    if (ec || offset < headerBytes + 132)
        return -1;
    std::ifstream in(path, std::ios::binary);
    in.seekg(offset - headerBytes);
    unsigned char h[12] = {};
    in.read(reinterpret_cast<char*>(h), std::streamsize(headerBytes));
    if (in.gcount() != headerBytes || h[0] != 0xE0 || h[1] != 0x7F || h[2] != 0x10 || h[3] != 0x00)
        return -1;
    const unsigned char* l = h + (xfer.isExplicitVR() ? 8 : 4);
    if (xfer.isExplicitVR() && !(h[5] == 'B' || h[5] == 'W'))
        return -1;
    const int64_t declared = int64_t(l[0]) | int64_t(l[1]) << 8 | int64_t(l[2]) << 16 | int64_t(l[3]) << 24;
    return declared == length ? offset : -1;
}

} // namespace fovea
