#include "VolumeFileHeader.h"

#include "Volume.h"
#include "VolumeChecks.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <itk_zlib.h>
#include <optional>
#include <string_view>
#include <vector>

namespace fovea {
namespace {

namespace fs = std::filesystem;

std::string lower(std::string_view s) {
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](char c) { return char(std::tolower(uint8_t(c))); });
    return out;
}

bool endsWithNoCase(const std::string& s, std::string_view suffix) {
    return s.size() >= suffix.size() && lower(s.substr(s.size() - suffix.size())) == suffix;
}

std::string_view trim(std::string_view s) {
    const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
    while (!s.empty() && space(s.front()))
        s.remove_prefix(1);
    while (!s.empty() && space(s.back()))
        s.remove_suffix(1);
    return s;
}

int64_t fileSize(const fs::path& file) {
    std::error_code ec;
    const auto size = fs::file_size(file, ec);
    return ec ? 0 : int64_t(size);
}

// The first HeaderScanBytes of the header file.
std::string headText(const fs::path& header) {
    std::ifstream in(header, std::ios::binary);
    std::string text(size_t(HeaderScanBytes), '\0');
    in.read(text.data(), HeaderScanBytes);
    text.resize(size_t(in.gcount()));
    return text;
}

// One header line and the offset just past its newline.
struct Line {
    std::string_view text;
    size_t end = 0;
    bool complete = false; // ended by a newline, not by the scanned text
};

std::optional<Line> nextLine(std::string_view text, size_t from) {
    if (from >= text.size())
        return std::nullopt;
    const size_t newline = text.find('\n', from);
    if (newline == std::string_view::npos)
        return Line{text.substr(from), text.size(), false};
    return Line{text.substr(from, newline - from), newline + 1, true};
}

std::optional<int64_t> parseInteger(std::string_view s) {
    const std::string text(trim(s));
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || end != text.c_str() + text.size() || errno != 0)
        return std::nullopt;
    return int64_t(v);
}

std::string quoted(const fs::path& p) {
    return "\"" + p.string() + "\"";
}

// The data file a header names, resolved next to it and checked to be a
// regular file. `header` names the header file in messages.
fs::path resolveDataFile(const fs::path& header, std::string_view name) {
    const std::string where = header.string() + ": data file \"" + std::string(name) + "\"";
    if (name.empty())
        throw InputError(header.string() + ": the data file name is empty");
    const std::string upper = lower(name);
    if (upper == "list" || upper.starts_with("list "))
        throw InputError(where + ": lists of data files are not supported");
    if (name.find('%') != std::string_view::npos)
        throw InputError(where + ": numbered data file patterns are not supported");
    const fs::path relative(name);
    if (relative.is_absolute() || relative.has_root_name() || relative.has_root_directory())
        throw InputError(where + " is an absolute path; it must lie next to the header");
    for (const fs::path& part : relative)
        if (part == "..")
            throw InputError(
                where + " leaves the header's folder (\"..\"); it must lie next to the header");
    const fs::path resolved = header.parent_path() / relative;
    std::error_code ec;
    const fs::file_status status = fs::status(resolved, ec);
    if (ec || !fs::exists(status))
        throw InputError(where + " does not exist (looked for " + quoted(resolved) + ")");
    if (!fs::is_regular_file(status))
        throw InputError(where + " is not a regular file (a FIFO, device or folder)");
    return resolved;
}

bool isTrue(std::string_view value) {
    const std::string v = lower(trim(value));
    return v == "true" || v == "1" || v == "yes";
}

// The data location an ElementDataFile value gives.
DataLocation metaImageData(const fs::path& header, std::string_view value, int64_t headerEnd,
                           int64_t headerSize, DataEncoding encoding) {
    DataLocation where;
    where.encoding = encoding;
    const bool local = lower(value) == "local";
    where.file = local ? header : resolveDataFile(header, value);
    // HeaderSize counts bytes to skip before raw data; compressed data follows the header directly.
    where.offset = (local ? headerEnd : 0) + (encoding == DataEncoding::Raw ? headerSize : 0);
    return where;
}

constexpr size_t MaxMetaImageLineBytes = 250;

// MetaIO reads NDims values for every array field (and as many channels as
// declared) one by one, even past the end of the header: a huge count
// loops for minutes (a timeout found by fuzz_volume_header). Fovea reads
// 2-D and 3-D single-channel images, so those counts are checked first.
void checkMetaImageCount(const fs::path& header, const std::string& key, std::string_view value) {
    const std::optional<int64_t> n = parseInteger(value);
    const bool dims = key == "ndims";
    if (!n || (dims ? (*n < 2 || *n > 3) : *n != 1))
        throw InputError(header.string() + ": MetaImage " + (dims ? "NDims" : "ElementNumberOfChannels") + " " +
                         std::string(value.substr(0, 20)) + " is not supported (" +
                         (dims ? "2 or 3" : "1") + ")");
}

// Without CompressedDataSize, MetaIO sizes its read of compressed data from
// the stream itself and, after a failed inflate, asked for 2^63 - 1 bytes
// (finding 16 of fuzz_volume_header). Every writer Fovea knows (ITK's
// MetaImageIO, MetaIO) writes the size, so it is required, and must be
// what follows the header.
void checkCompressedSize(const fs::path& header, const DataLocation& where, std::optional<int64_t> size) {
    if (!size)
        throw InputError(header.string() + ": compressed MetaImage data without CompressedDataSize");
    const int64_t onDisk = std::max<int64_t>(fileSize(where.file) - where.offset, 0);
    if (*size < 1 || *size > onDisk)
        throw InputError(header.string() + ": MetaImage CompressedDataSize " + std::to_string(*size) +
                         " does not fit the " + std::to_string(onDisk) + " bytes that follow the header");
}

// MetaImage: "Key = Value" lines up to ElementDataFile, which must be last.
DataLocation locateMetaImage(const fs::path& header) {
    const std::string text = headText(header);
    bool compressed = false;
    bool binary = true; // every writer says BinaryData; only an explicit False is text
    int64_t headerSize = 0;
    std::optional<int64_t> compressedSize;
    // MetaIO reads on past ElementDataFile, into the data, while a field it
    // requires is missing, where the line checks below do not reach (a
    // fortify abort from a 260-byte line there: fuzz finding 17).
    bool hasNDims = false, hasDimSize = false, hasElementType = false;
    for (auto line = nextLine(text, 0); line; line = nextLine(text, line->end)) {
        // MetaIO copies keys and values into fixed 255-byte buffers with
        // strcpy (an overflow, found by fuzz_volume_header): longer lines are
        // refused before MetaIO sees them.
        if (line->text.size() > MaxMetaImageLineBytes)
            throw InputError(header.string() + ": a MetaImage header line is longer than " +
                             std::to_string(MaxMetaImageLineBytes) + " bytes");
        // MetaIO reads keys as C strings: "NDims\0x = 1e20" is NDims to it
        // but not to the checks here (a timeout found by fuzz_volume_header).
        if (line->text.find('\0') != std::string_view::npos)
            throw InputError(header.string() + ": a MetaImage header line holds a NUL byte");
        const size_t equals = line->text.find('=');
        if (equals == std::string_view::npos)
            continue;
        const std::string key = lower(trim(line->text.substr(0, equals)));
        const std::string_view value = trim(line->text.substr(equals + 1));
        hasNDims = hasNDims || key == "ndims";
        hasDimSize = hasDimSize || key == "dimsize";
        hasElementType = hasElementType || key == "elementtype";
        if (key == "compresseddata")
            compressed = isTrue(value);
        else if (key == "binarydata")
            binary = isTrue(value);
        else if (key == "headersize")
            headerSize = std::max<int64_t>(parseInteger(value).value_or(0), 0);
        else if (key == "compresseddatasize")
            compressedSize = parseInteger(value);
        else if (key == "ndims" || key == "elementnumberofchannels")
            checkMetaImageCount(header, key, value);
        else if (key == "elementdatafile") {
            if (!hasNDims || !hasDimSize || !hasElementType)
                throw InputError(header.string() + ": the MetaImage header has no " +
                                 (!hasNDims ? "NDims" : (!hasDimSize ? "DimSize" : "ElementType")) +
                                 " before ElementDataFile");
            const DataLocation where = metaImageData(header, value, int64_t(line->end), headerSize,
                                                     compressed ? DataEncoding::Gzip
                                                                : (binary ? DataEncoding::Raw : DataEncoding::Text));
            if (compressed)
                checkCompressedSize(header, where, compressedSize);
            return where;
        }
    }
    throw InputError(header.string() + ": no ElementDataFile line in the first " +
                     formatBytes(HeaderScanBytes) + " of the MetaImage header");
}

DataEncoding nrrdEncoding(const fs::path& header, std::string_view value) {
    const std::string v = lower(trim(value));
    if (v == "raw")
        return DataEncoding::Raw;
    if (v == "txt" || v == "text" || v == "ascii")
        return DataEncoding::Text;
    if (v == "hex")
        return DataEncoding::Hex;
    if (v == "gz" || v == "gzip")
        return DataEncoding::Gzip;
    if (v == "bz2" || v == "bzip2")
        return DataEncoding::Bzip2;
    throw InputError(header.string() + ": unknown NRRD encoding \"" + v + "\"");
}

// NRRD: a magic line, "field: value" lines, then a blank line before
// attached data (or the end of a detached header).
DataLocation locateNrrd(const fs::path& header) {
    const std::string text = headText(header);
    if (!text.starts_with("NRRD"))
        throw InputError(header.string() + ": not a NRRD file (no NRRD magic)");
    std::optional<std::string> dataFile;
    DataLocation where;
    int64_t byteSkip = 0;
    std::optional<size_t> headerEnd;
    auto line = nextLine(text, 0);
    for (line = nextLine(text, line->end); line; line = nextLine(text, line->end)) {
        const std::string_view content = trim(line->text);
        if (content.empty() && line->complete) {
            headerEnd = line->end;
            break;
        }
        const size_t colon = content.find(':');
        if (content.starts_with('#') || colon == std::string_view::npos ||
            content.substr(colon).starts_with(":="))
            continue;
        const std::string field = lower(trim(content.substr(0, colon)));
        const std::string_view value = trim(content.substr(colon + 1));
        if (field == "data file" || field == "datafile")
            dataFile = std::string(value);
        else if (field == "encoding")
            where.encoding = nrrdEncoding(header, value);
        else if (field == "byte skip" || field == "byteskip")
            byteSkip = std::max<int64_t>(parseInteger(value).value_or(0), 0);
    }
    if (dataFile) {
        where.file = resolveDataFile(header, *dataFile);
        where.offset = 0;
    } else {
        if (!headerEnd && int64_t(text.size()) >= HeaderScanBytes)
            throw InputError(header.string() + ": NRRD header longer than " +
                             formatBytes(HeaderScanBytes));
        where.file = header;
        where.offset = headerEnd ? int64_t(*headerEnd) : int64_t(text.size());
    }
    if (where.encoding == DataEncoding::Raw)
        where.offset += byteSkip; // teem skips bytes of the decoded stream for the others
    return where;
}

uint32_t swapped(uint32_t v) {
    return __builtin_bswap32(v);
}

template <typename T> T field(const std::array<uint8_t, 540>& h, size_t at, bool swap) {
    T v;
    std::memcpy(&v, h.data() + at, sizeof v);
    if (swap) {
        std::array<uint8_t, sizeof(T)> bytes;
        std::memcpy(bytes.data(), &v, sizeof v);
        std::reverse(bytes.begin(), bytes.end());
        std::memcpy(&v, bytes.data(), sizeof v);
    }
    return v;
}

// The first bytes of a .nii or .nii.gz, decompressed for the latter.
std::array<uint8_t, 540> niftiHead(const fs::path& file, bool gz) {
    std::array<uint8_t, 540> head{};
    if (gz) {
        gzFile in = gzopen(file.c_str(), "rb");
        if (in) {
            gzread(in, head.data(), unsigned(head.size()));
            gzclose(in);
        }
    } else {
        std::ifstream in(file, std::ios::binary);
        in.read(reinterpret_cast<char*>(head.data()), std::streamsize(head.size()));
    }
    return head;
}

// ITK's NiftiImageIO hands pixdim, the quaternion and the sform to VNL,
// whose SVD aborts the process on a non-finite matrix and loops on a huge
// one (both found by fuzz_volume_header): they are checked here, before ITK
// reads the header.
// NIfTI-1: pixdim float[8] at 76, quatern_b..qoffset_z float[6] at 256,
// srow_x/y/z float[12] at 280; NIfTI-2: the same as doubles at 104, 352, 400.
void checkNiftiGeometryFields(const fs::path& file, const std::array<uint8_t, 540>& head, bool nifti1, bool swap) {
    struct Run {
        size_t at;
        int count;
    };
    const Run runs1[] = {{76, 8}, {256, 6}, {280, 12}}, runs2[] = {{104, 8}, {352, 6}, {400, 12}};
    for (const Run& run : nifti1 ? runs1 : runs2)
        for (int i = 0; i < run.count; ++i) {
            const double v = nifti1 ? double(field<float>(head, run.at + size_t(i) * 4, swap))
                                    : field<double>(head, run.at + size_t(i) * 8, swap);
            // Finite but huge values overflow inside the SVD and it never
            // converges (a 1 s timeout found by fuzz_volume_header); real ones are
            // voxel sizes, unit quaternions and offsets in mm.
            if (!(std::abs(v) <= MaxCoordinateMm))
                throw InputError(file.string() +
                                 ": the NIfTI voxel size or orientation (pixdim, quaternion, sform) holds NaN, "
                                 "infinite or out-of-range values (beyond ±1e7)");
        }
}

// NIfTI-1 (sizeof_hdr 348: bitpix int16 at 72, vox_offset float at 108) or
// NIfTI-2 (540: bitpix at 14, vox_offset int64 at 168), either byte order.
DataLocation locateNifti(const fs::path& file, bool gz) {
    const std::array<uint8_t, 540> head = niftiHead(file, gz);
    const uint32_t size = field<uint32_t>(head, 0, false);
    const bool swap = size != 348 && size != 540;
    const uint32_t sizeofHdr = swap ? swapped(size) : size;
    if (sizeofHdr != 348 && sizeofHdr != 540)
        throw InputError(file.string() + ": not a NIfTI file (sizeof_hdr is neither 348 nor 540)");
    const bool nifti1 = sizeofHdr == 348;
    const int16_t bitpix = field<int16_t>(head, nifti1 ? 72 : 14, swap);
    const double voxOffset =
        nifti1 ? double(field<float>(head, 108, swap)) : double(field<int64_t>(head, 168, swap));
    if (bitpix <= 0 || bitpix % 8 != 0)
        throw InputError(file.string() + ": NIfTI bitpix " + std::to_string(bitpix) +
                         " is not a whole byte count");
    if (!(voxOffset >= 0 && voxOffset < 0x1p62))
        throw InputError(file.string() + ": NIfTI vox_offset is not a byte offset");
    checkNiftiGeometryFields(file, head, nifti1, swap);
    DataLocation where;
    where.file = file;
    where.bytesPerVoxel = bitpix / 8;
    where.encoding = gz ? DataEncoding::Gzip : DataEncoding::Raw;
    where.offset = gz ? 0 : std::max(int64_t(voxOffset), int64_t(sizeofHdr));
    return where;
}

// a x b, saturating at the int64 maximum (only compared against).
int64_t saturatedProduct(int64_t a, int64_t b) {
    int64_t p = 0;
    return __builtin_mul_overflow(a, b, &p) ? INT64_MAX : p;
}

const char* encodingName(DataEncoding e) {
    switch (e) {
    case DataEncoding::Raw:
        return "raw";
    case DataEncoding::Text:
        return "text";
    case DataEncoding::Hex:
        return "hex";
    case DataEncoding::Gzip:
        return "gzip";
    case DataEncoding::Bzip2:
        return "bzip2";
    }
    return "?";
}

} // namespace

DataLocation locateVolumeData(const fs::path& header) {
    const std::string name = header.string();
    if (endsWithNoCase(name, ".mha") || endsWithNoCase(name, ".mhd"))
        return locateMetaImage(header);
    if (endsWithNoCase(name, ".nrrd") || endsWithNoCase(name, ".nhdr"))
        return locateNrrd(header);
    if (endsWithNoCase(name, ".nii"))
        return locateNifti(header, false);
    if (endsWithNoCase(name, ".nii.gz"))
        return locateNifti(header, true);
    throw InputError(name + ": not a .nrrd, .nhdr, .mha, .mhd, .nii or .nii.gz file name");
}

void checkDataSize(const DataLocation& where, int64_t voxels, int64_t bytesPerVoxel) {
    const int64_t onDisk = std::max<int64_t>(fileSize(where.file) - where.offset, 0);
    const int64_t raw = saturatedProduct(voxels, bytesPerVoxel);
    int64_t needed = raw;      // bytes on disk the declared voxels need at least
    int64_t capacity = onDisk; // raw bytes what is on disk can stand for
    switch (where.encoding) {
    case DataEncoding::Raw:
        break;
    case DataEncoding::Hex:
        needed = saturatedProduct(raw, 2);
        break;
    case DataEncoding::Text:
        needed = saturatedProduct(voxels, 2) - 1;
        break;
    case DataEncoding::Gzip:
        capacity = saturatedProduct(onDisk, GzipMaxRatio);
        break;
    case DataEncoding::Bzip2:
        capacity = saturatedProduct(onDisk, Bzip2MaxRatio);
        break;
    }
    const bool compressed =
        where.encoding == DataEncoding::Gzip || where.encoding == DataEncoding::Bzip2;
    if (compressed)
        needed = 1; // a compressed stream is never empty
    if (onDisk >= needed && capacity >= raw)
        return;
    const std::string declared = std::to_string(voxels) + " voxels of " +
                                 std::to_string(bytesPerVoxel) + " bytes (" + formatBytes(raw) +
                                 ")";
    if (compressed)
        throw InputError(where.file.string() + ": declares " + declared + " but holds " +
                         formatBytes(onDisk) + " of " + encodingName(where.encoding) +
                         " data, which cannot expand to more than " + formatBytes(capacity));
    throw InputError(where.file.string() + ": declares " + declared + " of " +
                     encodingName(where.encoding) + " data but only " + formatBytes(onDisk) +
                     " follow" +
                     (where.offset > 0 ? " byte " + std::to_string(where.offset) : std::string()) +
                     " (needs " + formatBytes(needed) + ")");
}

} // namespace fovea
