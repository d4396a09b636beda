#include "DicomFileChecks.h"

#include <dcmtk/dcmdata/dcxfer.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

namespace fovea {
namespace {

// DCMTK parses nested sequences recursively without a depth limit, so a
// crafted file overflows the stack (dcmdump itself does from ~10,000
// levels). Items are counted from their byte patterns, in both byte orders,
// before DCMTK sees the file: an undefined-length item stays open until its
// delimiter, a defined-length one until its last byte, so nesting by sizes
// counts as well as nesting by delimiters. Real data nests a few levels.
constexpr int MaxItemNesting = 32;
constexpr int64_t NestingScanLimit = int64_t(64) << 20;

struct NestingScan {
    int undefinedDepth = 0;
    std::vector<int64_t> definedEnds; // file offsets where open defined-length items end
    std::string reason;

    int depth() const { return undefinedDepth + int(definedEnds.size()); }
    void closeEndedItems(int64_t offset) {
        std::erase_if(definedEnds, [offset](int64_t end) { return end <= offset; });
    }
};

uint32_t word32(const unsigned char* b, bool littleEndian) {
    return littleEndian ? uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24
                        : uint32_t(b[3]) | uint32_t(b[2]) << 8 | uint32_t(b[1]) << 16 | uint32_t(b[0]) << 24;
}

// Looks at item and delimiter tags at positions [3, n - 5) of `b`, which
// starts at file offset `base`; sets scan.reason once too deep.
void countNesting(const unsigned char* b, size_t n, int64_t base, NestingScan& scan) {
    for (size_t p = 3; p + 5 < n && scan.reason.empty(); ++p) {
        const auto* hit = static_cast<const unsigned char*>(std::memchr(b + p, 0xE0, n - 5 - p));
        if (!hit)
            break;
        p = size_t(hit - b);
        // (FFFE,E000) item, (FFFE,E00D) item delimiter: LE "FE FF 00 E0", BE "FF FE E0 00".
        const bool le = b[p - 3] == 0xFE && b[p - 2] == 0xFF, be = b[p - 2] == 0xFF && b[p - 1] == 0xFE;
        const bool leItem = le && b[p - 1] == 0x00, beItem = be && b[p + 1] == 0x00;
        if (leItem || beItem) {
            const unsigned char* lengthBytes = b + p + (leItem ? 1 : 2);
            if (lengthBytes + 4 > b + n)
                continue;
            const uint32_t length = word32(lengthBytes, leItem);
            const int64_t valueStart = base + int64_t(lengthBytes - b) + 4;
            scan.closeEndedItems(valueStart);
            if (length == 0xFFFFFFFF)
                ++scan.undefinedDepth;
            else if (length > 0)
                scan.definedEnds.push_back(valueStart + int64_t(length));
        } else if ((le && b[p - 1] == 0x0D) || (be && b[p + 1] == 0x0D)) {
            scan.undefinedDepth = std::max(scan.undefinedDepth - 1, 0);
        }
        if (scan.depth() > MaxItemNesting)
            scan.reason = "sequences nested deeper than " + std::to_string(MaxItemNesting) + " levels";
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
    NestingScan scan;
    int64_t scanned = 0;
    size_t carried = 0;
    while (scan.reason.empty() && scanned < NestingScanLimit) {
        const ssize_t got = ::read(fd, b + carried, Chunk);
        if (got <= 0)
            break;
        const size_t n = carried + size_t(got);
        countNesting(b, n, scanned - int64_t(carried), scan);
        scanned += got;
        // Keep the tail for patterns across the boundary; a pattern is only
        // taken once its length bytes are in the buffer, and positions p < 3
        // of the next chunk are never tested, so nothing is counted twice.
        carried = std::min(n, Carry);
        std::memmove(b, b + n - carried, carried);
    }
    ::close(fd);
    return scan.reason;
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
    NestingScan scan;
    countNesting(bytes, size, 0, scan);
    return scan.reason;
}

} // namespace fovea
