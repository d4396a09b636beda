#include "DicomFileChecks.h"

#include "RegularFile.h"

#include <dcmtk/dcmdata/dcuid.h>
#include <zlib.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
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
// DCMTK cannot leave a value of a deflated stream on disk to read later: it
// holds the whole inflated dataset, twice while a header read and the pixel
// read overlap. Deflate packs up to ~1000:1, so a 1 MB file may claim a GiB.
constexpr int64_t MaxInflatedDatasetBytes = int64_t(64) << 20;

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

// Where a deflated dataset starts: after the file meta group (explicit VR
// little endian, PS3.10 7.1) of a file whose transfer syntax is Deflated
// Explicit VR Little Endian; 0 for any other file. The group is walked
// element by element from the bytes read so far; a meta group that does
// not fit them, or whose group length disagrees with its elements, is
// damaged when the rest is deflated (DCMTK would start inflating elsewhere
// than the scan did).
struct DeflateStart {
    size_t offset = 0;
    std::string reason;
};

// Explicit VRs whose length takes 4 bytes after 2 reserved ones (PS3.5 7.1.2).
bool hasLongLength(const unsigned char* vr) {
    constexpr const char* LongVrs[] = {"OB", "OD", "OF", "OL", "OV", "OW", "SQ", "SV", "UC", "UN", "UR", "UT", "UV"};
    return std::any_of(std::begin(LongVrs), std::end(LongVrs),
                       [vr](const char* v) { return vr[0] == v[0] && vr[1] == v[1]; });
}

DeflateStart deflatedDatasetStart(const unsigned char* b, size_t n, bool wholeFile) {
    if (n < 132 || std::memcmp(b + 128, "DICM", 4) != 0)
        return {};
    size_t p = 132;
    std::string syntax;
    int64_t groupEnd = -1;
    while (p + 8 <= n && b[p] == 0x02 && b[p + 1] == 0x00) {
        const unsigned element = unsigned(b[p + 2]) | unsigned(b[p + 3]) << 8;
        const bool longForm = hasLongLength(b + p + 4);
        size_t header = 8;
        uint32_t length = uint32_t(b[p + 6]) | uint32_t(b[p + 7]) << 8;
        if (longForm) {
            if (p + 12 > n)
                break;
            header = 12;
            length = word32(b + p + 8, true);
        }
        if (length == 0xFFFFFFFF || p + header + length > n) {
            const bool deflated = syntax.rfind(UID_DeflatedExplicitVRLittleEndianTransferSyntax, 0) == 0;
            return deflated ? DeflateStart{0, "damaged file meta header"} : DeflateStart{};
        }
        const char* value = reinterpret_cast<const char*>(b + p + header);
        if (element == 0x0000 && length == 4)
            groupEnd = int64_t(p + header + 4) + int64_t(word32(b + p + header, true));
        if (element == 0x0010)
            syntax.assign(value, strnlen(value, length));
        p += header + length;
    }
    while (!syntax.empty() && (syntax.back() == ' ' || syntax.back() == '\0'))
        syntax.pop_back();
    if (syntax != UID_DeflatedExplicitVRLittleEndianTransferSyntax)
        return {};
    if (p + 8 > n && !wholeFile) // the meta group runs past what was read: no start to trust
        return {0, "damaged file meta header (longer than the first MiB of the file)"};
    if (groupEnd >= 0 && groupEnd != int64_t(p))
        return {0, "damaged file meta header (its group length disagrees with its elements)"};
    return {p, {}};
}

// Inflates the raw deflate stream (RFC 1951, as PS3.5 A.5 and DCMTK read it)
// of a deflated dataset for the nesting scan, never holding more than a
// chunk: the nesting is in the inflated bytes, invisible in the file's.
class InflatedBytes {
  public:
    InflatedBytes(int fd, const unsigned char* already, size_t count) : m_fd(fd), m_pending(already, already + count) {
        m_ok = inflateInit2(&m_z, -MAX_WBITS) == Z_OK;
    }
    ~InflatedBytes() { inflateEnd(&m_z); }
    InflatedBytes(const InflatedBytes&) = delete;
    InflatedBytes& operator=(const InflatedBytes&) = delete;

    // Up to `size` inflated bytes into `out`; 0 at the stream's end, -1 when damaged.
    ssize_t read(unsigned char* out, size_t size) {
        m_z.next_out = out;
        m_z.avail_out = uInt(size);
        while (m_ok && !m_ended && m_z.avail_out > 0) {
            if (m_z.avail_in == 0 && !refill())
                break;
            const int status = inflate(&m_z, Z_NO_FLUSH);
            m_ended = status == Z_STREAM_END;
            m_ok = status == Z_OK || status == Z_STREAM_END || (status == Z_BUF_ERROR && m_z.avail_in > 0);
        }
        if (!m_ok)
            return -1;
        return ssize_t(size - m_z.avail_out);
    }

  private:
    bool refill() {
        if (!m_pending.empty()) {
            m_input.swap(m_pending);
            m_pending.clear();
        } else {
            m_input.resize(size_t(1) << 16);
            const ssize_t got = ::read(m_fd, m_input.data(), m_input.size());
            if (got <= 0)
                return false;
            m_input.resize(size_t(got));
        }
        m_z.next_in = m_input.data();
        m_z.avail_in = uInt(m_input.size());
        return true;
    }

    int m_fd;
    std::vector<unsigned char> m_pending, m_input;
    z_stream m_z{};
    bool m_ok = false, m_ended = false;
};

// Scans the bytes `next` gives, chunk by chunk (patterns may straddle chunks,
// so the last bytes of each are carried over), up to `limit` bytes; sets
// `exceeded` when more were there.
template <typename Next>
std::string scanChunks(Next&& next, int64_t limit, bool& exceeded, unsigned char* b, size_t chunk, bool& damaged) {
    constexpr size_t Carry = 8;
    NestingScan scan;
    int64_t scanned = 0;
    size_t carried = 0;
    exceeded = damaged = false;
    while (scan.reason.empty()) {
        if (scanned >= limit) {
            unsigned char probe = 0;
            exceeded = next(&probe, 1) > 0;
            break;
        }
        const ssize_t got = next(b + carried, chunk);
        damaged = got < 0;
        if (got <= 0)
            break;
        const size_t n = carried + size_t(got);
        countNesting(b, n, scanned - int64_t(carried), scan);
        scanned += got;
        // A pattern is only taken once its length bytes are in the buffer,
        // and positions p < 3 of the next chunk are never tested, so nothing
        // is counted twice.
        carried = std::min(n, Carry);
        std::memmove(b, b + n - carried, carried);
    }
    return scan.reason;
}

// One pass over the file, read in chunks into a per-thread buffer; a
// deflated dataset is scanned as DCMTK will see it, inflated, and refused
// when it inflates past what Fovea lets DCMTK hold of one file.
std::string checkNesting(const RegularFile& file) {
    constexpr size_t Chunk = size_t(1) << 20, Carry = 8;
    thread_local const std::unique_ptr<unsigned char[]> buffer(new unsigned char[Chunk + Carry]);
    unsigned char* b = buffer.get();
    // The first chunk, read once: it holds the meta group, and a plain file's
    // scan starts with it.
    const ssize_t head = ::pread(file.fd(), b, Chunk, 0);
    if (head < 0)
        return "cannot be read";
    const DeflateStart deflated = deflatedDatasetStart(b, size_t(head), head == file.size());
    if (!deflated.reason.empty())
        return deflated.reason;
    bool exceeded = false, damaged = false;
    if (deflated.offset == 0) {
        int64_t offset = 0;
        auto raw = [&](unsigned char* out, size_t size) {
            const ssize_t n = offset == 0 ? head : ::pread(file.fd(), out, size, off_t(offset));
            offset += std::max<ssize_t>(n, 0);
            return n;
        };
        return scanChunks(raw, NestingScanLimit, exceeded, b, Chunk, damaged);
    }
    // The deflated bytes already read go to the inflater first (it copies
    // them: the buffer then takes the inflated ones).
    if (::lseek(file.fd(), off_t(head), SEEK_SET) < 0)
        return "cannot be read";
    InflatedBytes inflated(file.fd(), b + deflated.offset, size_t(head) - deflated.offset);
    auto next = [&](unsigned char* out, size_t size) { return inflated.read(out, size); };
    std::string reason = scanChunks(next, MaxInflatedDatasetBytes, exceeded, b, Chunk, damaged);
    if (reason.empty() && exceeded)
        reason = "deflated dataset inflates to more than " + std::to_string(MaxInflatedDatasetBytes >> 20) +
                 " MiB, more than Fovea reads from one deflated file";
    if (reason.empty() && damaged)
        reason = "damaged deflated dataset (the deflate stream is corrupt)";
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
    const RegularFile file(path);
    if (!file.ok())
        return file.error();
    if (file.size() == 0)
        return "empty file";
    unsigned char head[132] = {};
    const ssize_t got = ::pread(file.fd(), head, sizeof head, 0);
    if (got < 0)
        return "cannot be read";
    if (!looksLikeDicom(head, size_t(got)))
        return "not a DICOM file (no DICM marker)";
    return checkNesting(file);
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
