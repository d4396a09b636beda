#include "DicomHeader.h"

#include "DicomCodecs.h"
#include "DicomFileChecks.h"
#include "DicomJpeg2000.h"
#include "DicomPrefix.h"
#include "VolumeChecks.h"

#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <dcmtk/dcmdata/dcpixel.h>
#include <dcmtk/dcmdata/dcpixseq.h>
#include <dcmtk/dcmdata/dcpxitem.h>
#include <dcmtk/dcmdata/dcstack.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmdata/dcxfer.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <new>

namespace fovea {
namespace {

struct Reject {
    std::string reason;
};

std::string getString(DcmItem& item, const DcmTagKey& tag) {
    OFString value;
    if (item.findAndGetOFStringArray(tag, value).good())
        return std::string(value.c_str());
    return {};
}

bool getDoubles(DcmItem& item, const DcmTagKey& tag, double* out, unsigned long count) {
    for (unsigned long i = 0; i < count; ++i) {
        Float64 v = 0;
        if (item.findAndGetFloat64(tag, v, i).bad() || !std::isfinite(v))
            return false;
        out[i] = v;
    }
    // More values than the attribute has means a malformed element.
    Float64 extra = 0;
    return item.findAndGetFloat64(tag, extra, count).bad();
}

std::optional<int> getUint16(DcmItem& item, const DcmTagKey& tag) {
    Uint16 v = 0;
    if (item.findAndGetUint16(tag, v).good())
        return int(v);
    return std::nullopt;
}

// A 16-bit attribute whose VR follows PixelRepresentation (US or SS).
std::optional<int32_t> getStoredValue(DcmItem& item, const DcmTagKey& tag, bool isSigned) {
    Uint16 u = 0;
    Sint16 s = 0;
    if (item.findAndGetUint16(tag, u).good())
        return isSigned ? int32_t(int16_t(u)) : int32_t(u);
    if (item.findAndGetSint16(tag, s).good())
        return isSigned ? int32_t(s) : int32_t(uint16_t(s));
    return std::nullopt;
}

PixelLayout readLayout(DcmItem& ds) {
    PixelLayout l;
    const auto rows = getUint16(ds, DCM_Rows), columns = getUint16(ds, DCM_Columns);
    if (!rows || !columns || *rows == 0 || *columns == 0)
        throw Reject{"Rows or Columns missing or zero"};
    l.rows = *rows;
    l.columns = *columns;
    if (getUint16(ds, DCM_SamplesPerPixel).value_or(1) != 1)
        throw Reject{"colour images (SamplesPerPixel > 1) are not supported"};
    // GDCM (the JPEG 2000 decoder) asserts, and so aborts the process, on a
    // photometric interpretation it does not know (found by fuzz_dicom_file).
    const std::string photometric = getString(ds, DCM_PhotometricInterpretation);
    if (!photometric.empty() && photometric != "MONOCHROME1" && photometric != "MONOCHROME2")
        throw Reject{"PhotometricInterpretation " + photometric.substr(0, 32) +
                     " is not supported (MONOCHROME1 or MONOCHROME2)"};
    l.bitsAllocated = getUint16(ds, DCM_BitsAllocated).value_or(0);
    if (l.bitsAllocated != 8 && l.bitsAllocated != 16)
        throw Reject{"BitsAllocated " + std::to_string(l.bitsAllocated) + " is not supported (8 or 16)"};
    l.bitsStored = getUint16(ds, DCM_BitsStored).value_or(l.bitsAllocated);
    if (l.bitsStored < 1 || l.bitsStored > l.bitsAllocated)
        throw Reject{"BitsStored " + std::to_string(l.bitsStored) + " exceeds BitsAllocated " +
                     std::to_string(l.bitsAllocated)};
    l.highBit = getUint16(ds, DCM_HighBit).value_or(l.bitsStored - 1);
    if (l.highBit < l.bitsStored - 1 || l.highBit >= l.bitsAllocated)
        throw Reject{"HighBit " + std::to_string(l.highBit) + " does not fit BitsStored " +
                     std::to_string(l.bitsStored) + " in BitsAllocated " + std::to_string(l.bitsAllocated)};
    const int representation = getUint16(ds, DCM_PixelRepresentation).value_or(0);
    if (representation > 1)
        throw Reject{"PixelRepresentation " + std::to_string(representation) + " is invalid"};
    l.isSigned = representation == 1;
    Sint32 frames = 1;
    if (ds.tagExistsWithValue(DCM_NumberOfFrames) && ds.findAndGetSint32(DCM_NumberOfFrames, frames).bad())
        throw Reject{"NumberOfFrames is not a number"};
    if (frames < 1)
        throw Reject{"NumberOfFrames " + std::to_string(frames) + " is invalid"};
    l.frameCount = frames;
    if (l.bytesPerFrame() > MaxFrameBytes)
        throw Reject{"a frame of " + std::to_string(l.rows) + "x" + std::to_string(l.columns) +
                     " pixels is too large"};
    return l;
}

void checkTransferSyntax(const DcmXfer& xfer, PixelLayout& layout) {
    layout.encapsulated = xfer.isEncapsulated();
    if (!layout.encapsulated)
        return;
    switch (xfer.getXfer()) {
    case EXS_JPEGProcess1: case EXS_JPEGProcess2_4: case EXS_JPEGProcess14: case EXS_JPEGProcess14SV1:
    case EXS_JPEGLSLossless: case EXS_JPEGLSLossy: case EXS_RLELossless:
    case EXS_JPEG2000LosslessOnly: case EXS_JPEG2000: // decoded through GDCM
        return;
    default:
        throw Reject{std::string("unsupported transfer syntax ") + xfer.getXferName() + " (" +
                     xfer.getXferID() + ")"};
    }
}

uint32_t littleEndian32(const unsigned char* b) {
    return uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24;
}

bool readAt(std::ifstream& in, int64_t offset, unsigned char* bytes, std::streamsize count) {
    in.seekg(offset);
    return bool(in.read(reinterpret_cast<char*>(bytes), count));
}

// GDCM reads the fragments from the file again, up to the sequence
// delimiter, and asserts that it is there with a zero length (an abort found
// by fuzz_dicom_file: DCMTK took a delimiter of length 0xFC000000). So the
// items DCMTK read are walked in the file as GDCM will walk them, from where
// DCMTK found the PixelData value, and must end with the delimiter exactly.
void checkFragmentsDelimited(const std::string& path, DcmPixelSequence& fragments) {
    const std::optional<int64_t> start = pixelDataValueOffset(path);
    std::ifstream in(path, std::ios::binary);
    constexpr unsigned char Encapsulated[] = {0xE0, 0x7F, 0x10, 0x00, 'O', 'B', 0, 0, 0xFF, 0xFF, 0xFF, 0xFF};
    unsigned char header[sizeof Encapsulated];
    if (!start || *start < int64_t(sizeof header) || !readAt(in, *start - int64_t(sizeof header), header, sizeof header) ||
        !std::equal(header, header + sizeof header, Encapsulated))
        throw Reject{"the JPEG 2000 pixel data does not start as an encapsulated OB element"};
    int64_t offset = *start;
    for (unsigned long i = 0; i < fragments.card(); ++i) {
        unsigned char tag[8];
        if (!readAt(in, offset, tag, 8) || littleEndian32(tag) != 0xE000FFFE)
            throw Reject{"pixel data item " + std::to_string(i) + " is not where the items before it end"};
        offset += 8 + int64_t(littleEndian32(tag + 4));
    }
    unsigned char delimiter[8];
    if (!readAt(in, offset, delimiter, 8) || littleEndian32(delimiter) != 0xE0DDFFFE)
        throw Reject{"the JPEG 2000 pixel data has no sequence delimiter"};
    if (littleEndian32(delimiter + 4) != 0)
        throw Reject{"the JPEG 2000 pixel data's sequence delimiter has a length of " +
                     std::to_string(littleEndian32(delimiter + 4)) + " bytes instead of 0"};
}

// GDCM decodes a code stream into a buffer sized from the DICOM header and
// writes what the code stream's own SIZ says (a 2080-column stream in a
// 32-column file overran it: a segfault found by fuzz_dicom_file). Every
// code stream in the pixel data must have the header's size, one component
// at full resolution, and no more bits than are allocated.
void checkJpeg2000CodeStreams(DcmItem& ds, const PixelLayout& layout, E_TransferSyntax syntax,
                              const std::string& path) {
    DcmElement* element = nullptr;
    DcmPixelSequence* fragments = nullptr;
    if (ds.findAndGetElement(DCM_PixelData, element).bad() || !element)
        return; // "no pixel data" is checkPixelData's
    auto* pixels = dynamic_cast<DcmPixelData*>(element);
    if (!pixels || pixels->getEncapsulatedRepresentation(syntax, nullptr, fragments).bad() || !fragments)
        throw Reject{"the JPEG 2000 pixel data is not a sequence of fragments"};
    for (unsigned long i = 1; i < fragments->card(); ++i) { // item 0 is the offset table
        DcmPixelItem* item = nullptr;
        Uint8* bytes = nullptr;
        if (fragments->getItem(item, i).bad() || !item || item->getUint8Array(bytes).bad() || !bytes)
            continue;
        const std::optional<Jpeg2000Size> size = readJpeg2000Size(bytes, item->getLength());
        if (!size)
            continue; // a continuation fragment of a frame
        if (!size->valid)
            throw Reject{"fragment " + std::to_string(i) + " holds a malformed JPEG 2000 SIZ marker"};
        if (size->width != layout.columns || size->height != layout.rows)
            throw Reject{"fragment " + std::to_string(i) + " is a JPEG 2000 image of " + std::to_string(size->width) +
                         "x" + std::to_string(size->height) + " pixels, but Columns x Rows is " +
                         std::to_string(layout.columns) + "x" + std::to_string(layout.rows)};
        if (size->components != 1 || size->subsampled)
            throw Reject{"fragment " + std::to_string(i) + " is a JPEG 2000 image of " +
                         std::to_string(size->components) + " components or subsampled; only grey images are supported"};
        if (size->maxPrecision > layout.bitsAllocated)
            throw Reject{"fragment " + std::to_string(i) + " holds " + std::to_string(size->maxPrecision) +
                         "-bit JPEG 2000 samples, more than BitsAllocated " + std::to_string(layout.bitsAllocated)};
    }
    checkFragmentsDelimited(path, *fragments);
}

// Whether GDCM takes an element read with VR `read` for its dictionary's
// `dictionary` VR: the same VR, or one of the VRs a multi-VR entry allows.
// Entries without a rule (unknown, internal) are left alone.
bool sameVrForGdcm(DcmEVR read, DcmEVR dictionary) {
    if (read == dictionary)
        return true;
    switch (dictionary) {
    case EVR_xs: return read == EVR_US || read == EVR_SS;
    case EVR_ox: case EVR_px: return read == EVR_OB || read == EVR_OW;
    case EVR_lt: return read == EVR_US || read == EVR_SS || read == EVR_OW;
    default: return !DcmVR(dictionary).isStandard();
    }
}

// JPEG 2000 frames are decoded by GDCM, which parses the file again, itself.
// Where the two parsers could disagree, GDCM is not handed the file: an
// element of a non-standard VR (DCMTK reads a 2-byte length, GDCM a 4-byte
// one, then allocates and zero-fills that: a 1 s timeout found by
// fuzz_dicom_file), a public element whose VR is not its dictionary's (GDCM
// asserts on BitsStored read as UI: an abort found by fuzz_dicom_file), a
// missing PhotometricInterpretation (GDCM asserts), or a code stream of
// another size than the header's.
void refuseNonStandardVrs(DcmItem& item) {
    DcmStack stack;
    while (item.nextObject(stack, OFTrue).good()) {
        DcmObject* object = stack.top();
        const DcmEVR vr = object->ident();
        char tag[16];
        std::snprintf(tag, sizeof tag, "(%04X,%04X)", object->getGTag(), object->getETag());
        if (vr == EVR_UNKNOWN || vr == EVR_UNKNOWN2B)
            throw Reject{std::string("element ") + tag + " has a non-standard VR, which the JPEG 2000 decoder " +
                         "would read differently"};
        // Pixel data (checked with its code streams) and DCMTK's internal
        // classes for it carry no VR of the file's.
        const bool pixels = vr == EVR_PixelData || vr == EVR_OverlayData || vr == EVR_pixelSQ || vr == EVR_pixelItem;
        const DcmEVR read = DcmVR(vr).getValidEVR();
        if (pixels || object->getTag().isPrivate() || read == EVR_UN || !DcmVR(read).isStandard())
            continue;
        const DcmEVR dictionary = DcmTag(object->getTag().getXTag()).getEVR();
        if (!sameVrForGdcm(read, dictionary))
            throw Reject{std::string("element ") + tag + " has VR " + DcmVR(read).getVRName() + " instead of " +
                         DcmVR(dictionary).getVRName() + ", which the JPEG 2000 decoder cannot read"};
    }
}

void checkForGdcm(DcmFileFormat& file, const PixelLayout& layout, const DcmXfer& xfer, const std::string& path) {
    const bool jpeg2000 = xfer.getXfer() == EXS_JPEG2000LosslessOnly || xfer.getXfer() == EXS_JPEG2000;
    if (!layout.encapsulated || !jpeg2000)
        return;
    DcmDataset& ds = *file.getDataset();
    if (getString(ds, DCM_PhotometricInterpretation).empty())
        throw Reject{"PhotometricInterpretation is missing (JPEG 2000 needs it)"};
    checkJpeg2000CodeStreams(ds, layout, xfer.getXfer(), path);
    // The meta header too: GDCM reads it with the same rule (a timeout found
    // by fuzz_dicom_file with a non-standard VR in group 0002).
    if (DcmMetaInfo* meta = file.getMetaInfo())
        refuseNonStandardVrs(*meta);
    refuseNonStandardVrs(ds);
}

// Never trust the header: the pixel data must be as long as the sizes say.
void checkUncompressedLength(const PixelLayout& l, int64_t length) {
    const int64_t needed = l.bytesPerFrame() * l.frameCount;
    if (needed > int64_t(0xFFFFFFFE))
        throw Reject{"Rows x Columns x Frames (" + std::to_string(l.rows) + "x" + std::to_string(l.columns) + "x" +
                     std::to_string(l.frameCount) + ") needs " + std::to_string(needed) +
                     " bytes, more than a DICOM pixel data element can hold"};
    if (length < needed)
        throw Reject{"pixel data holds " + std::to_string(length) + " bytes but Rows x Columns x Frames (" +
                     std::to_string(l.rows) + "x" + std::to_string(l.columns) + "x" +
                     std::to_string(l.frameCount) + ") needs " + std::to_string(needed)};
}

// The pixel data of a fully parsed file. Its pixels are decoded through
// DCMTK: only the prefix parse (parseHeaderPrefix), which found the element
// by parsing up to it, may hand out a file offset to read them directly.
// Bytes that merely look like a PixelData header (say, at the end of a
// trailing element's value) are never trusted for that.
// DCMTK's RLE decoder follows the segment offsets of each frame's RLE
// header without checking them against the fragment: an offset of 3.6e9 in
// a 1248-byte fragment read wild memory (a segfault found by
// fuzz_dicom_file). PS3.5 Annex G: one fragment per frame, starting with a
// 64-byte header of the segment count (one segment per byte of a sample)
// and the segments' offsets, the first 64, in order, inside the fragment.
void checkRleFragments(DcmPixelSequence& fragments, const PixelLayout& l) {
    const int64_t frames = int64_t(fragments.card()) - 1;
    if (frames != l.frameCount)
        throw Reject{"RLE pixel data holds " + std::to_string(frames) + " fragments for " +
                     std::to_string(l.frameCount) + " frames (RLE has one fragment per frame)"};
    const uint32_t segments = uint32_t((l.bitsAllocated + 7) / 8);
    for (unsigned long i = 1; i < fragments.card(); ++i) {
        DcmPixelItem* item = nullptr;
        Uint8* bytes = nullptr;
        const std::string which = "RLE fragment " + std::to_string(i);
        if (fragments.getItem(item, i).bad() || !item || item->getUint8Array(bytes).bad() || !bytes ||
            item->getLength() < 64)
            throw Reject{which + " is shorter than its 64-byte header"};
        const uint32_t length = item->getLength();
        if (littleEndian32(bytes) != segments)
            throw Reject{which + " holds " + std::to_string(littleEndian32(bytes)) + " segments; " +
                         std::to_string(segments) + " are needed for " + std::to_string(l.bitsAllocated) +
                         "-bit samples"};
        uint32_t previous = 0;
        for (uint32_t k = 0; k < segments; ++k) {
            const uint32_t offset = littleEndian32(bytes + 4 * (k + 1));
            if ((k == 0 && offset != 64) || offset <= previous || offset >= length)
                throw Reject{which + ": segment " + std::to_string(k + 1) + " starts at byte " +
                             std::to_string(offset) + ", outside its " + std::to_string(length) +
                             "-byte fragment or out of order"};
            previous = offset;
        }
    }
}

void checkPixelData(DcmDataset& ds, const DcmXfer& xfer, const PixelLayout& l, const std::string& path) {
    DcmElement* element = nullptr;
    if (ds.findAndGetElement(DCM_PixelData, element).bad() || !element)
        throw Reject{"no pixel data"};
    if (!l.encapsulated) {
        const int64_t length = element->getLengthField();
        checkUncompressedLength(l, length);
        // Deflated files hold the value compressed: the file may be smaller.
        if (xfer.getXfer() == EXS_DeflatedLittleEndianExplicit)
            return;
        std::error_code ec;
        const auto fileSize = int64_t(std::filesystem::file_size(path, ec));
        if (ec || length > fileSize)
            throw Reject{"pixel data declares " + std::to_string(length) + " bytes but the file holds only " +
                         std::to_string(ec ? 0 : fileSize)};
        return;
    }
    auto* pixels = dynamic_cast<DcmPixelData*>(element);
    DcmPixelSequence* sequence = nullptr;
    if (!pixels || pixels->getEncapsulatedRepresentation(xfer.getXfer(), nullptr, sequence).bad() || !sequence)
        throw Reject{"compressed pixel data is missing or not encapsulated"};
    // Item 0 is the offset table; every frame needs at least one fragment.
    const int64_t fragments = int64_t(sequence->card()) - 1;
    if (fragments < l.frameCount)
        throw Reject{"compressed pixel data holds " + std::to_string(std::max<int64_t>(fragments, 0)) +
                     " fragments for " + std::to_string(l.frameCount) + " frames"};
    if (xfer.getXfer() == EXS_RLELossless)
        checkRleFragments(*sequence, l);
}

// The first item of a functional-group macro sequence, per-frame before shared.
DcmItem* macroItem(DcmItem* perFrame, DcmItem* shared, const DcmTagKey& sequence) {
    DcmItem* item = nullptr;
    if (perFrame && perFrame->findAndGetSequenceItem(sequence, item, 0).good() && item)
        return item;
    if (shared && shared->findAndGetSequenceItem(sequence, item, 0).good() && item)
        return item;
    return nullptr;
}

void readOrientation(DcmItem& item, DicomFileHeader& h) {
    double iop[6];
    if (!getDoubles(item, DCM_ImageOrientationPatient, iop, 6))
        throw Reject{"ImageOrientationPatient is missing or not 6 finite numbers"};
    const Vec3 row{iop[0], iop[1], iop[2]}, column{iop[3], iop[4], iop[5]};
    if (std::abs(norm(row) - 1) > 1e-2 || std::abs(norm(column) - 1) > 1e-2 || std::abs(dot(row, column)) > 1e-2)
        throw Reject{"ImageOrientationPatient is not two orthogonal unit vectors"};
    h.rowDirection = normalized(row);
    h.columnDirection = normalized(cross(cross(h.rowDirection, column), h.rowDirection));
}

void readPixelMeasures(DcmItem& item, DicomFileHeader& h) {
    double spacing[2];
    if (getDoubles(item, DCM_PixelSpacing, spacing, 2) && spacing[0] > 0 && spacing[1] > 0) {
        h.rowSpacing = spacing[0];
        h.columnSpacing = spacing[1];
    } else {
        h.notes.push_back("PixelSpacing is missing or invalid; 1 mm assumed");
    }
    Float64 thickness = 0;
    if (item.findAndGetFloat64(DCM_SliceThickness, thickness).good() && std::isfinite(thickness) && thickness > 0)
        h.sliceThickness = thickness;
}

void readRescale(DcmItem* item, DicomFrame& frame) {
    Float64 slope = 1, intercept = 0;
    if (item && item->findAndGetFloat64(DCM_RescaleSlope, slope).bad())
        slope = 1;
    if (item && item->findAndGetFloat64(DCM_RescaleIntercept, intercept).bad())
        intercept = 0;
    if (!std::isfinite(slope) || !std::isfinite(intercept) || slope == 0)
        throw Reject{"RescaleSlope/RescaleIntercept are not finite or the slope is zero"};
    frame.slope = slope;
    frame.intercept = intercept;
}

Vec3 readPosition(DcmItem* item) {
    double p[3];
    if (!item || !getDoubles(*item, DCM_ImagePositionPatient, p, 3))
        throw Reject{"ImagePositionPatient is missing or not 3 finite numbers"};
    for (double c : p)
        if (std::abs(c) > MaxCoordinateMm)
            throw Reject{"ImagePositionPatient " + std::to_string(c) + " mm lies beyond ±1e7 mm (10 km)"};
    return {p[0], p[1], p[2]};
}

// Classic single-frame images keep geometry at the top level.
void readClassicGeometry(DcmDataset& ds, DicomFileHeader& h) {
    if (h.layout.frameCount != 1)
        throw Reject{"multi-frame image without per-frame functional groups (no per-frame positions)"};
    readOrientation(ds, h);
    readPixelMeasures(ds, h);
    DicomFrame frame;
    frame.position = readPosition(&ds);
    readRescale(&ds, frame);
    h.frames.push_back(frame);
}

// Enhanced multi-frame images (PS3.3 C.7.6.16): per-frame positions, the
// rest usually shared. Orientation and pixel measures come from frame 0.
void readEnhancedGeometry(DcmDataset& ds, DicomFileHeader& h) {
    DcmItem* shared = nullptr;
    ds.findAndGetSequenceItem(DCM_SharedFunctionalGroupsSequence, shared, 0);
    DcmSequenceOfItems* perFrame = nullptr;
    if (ds.findAndGetSequence(DCM_PerFrameFunctionalGroupsSequence, perFrame).bad() || !perFrame ||
        int64_t(perFrame->card()) != h.layout.frameCount)
        throw Reject{"PerFrameFunctionalGroupsSequence does not hold one item per frame (NumberOfFrames " +
                     std::to_string(h.layout.frameCount) + ")"};
    h.frames.reserve(size_t(h.layout.frameCount));
    unsigned long index = 0;
    for (DcmObject* object = perFrame->nextInContainer(nullptr); object;
         object = perFrame->nextInContainer(object), ++index) {
        auto* frameItem = dynamic_cast<DcmItem*>(object);
        if (index == 0) {
            DcmItem* orientation = macroItem(frameItem, shared, DCM_PlaneOrientationSequence);
            if (!orientation)
                throw Reject{"ImageOrientationPatient is missing or not 6 finite numbers"};
            readOrientation(*orientation, h);
            DcmItem* measures = macroItem(frameItem, shared, DCM_PixelMeasuresSequence);
            if (measures)
                readPixelMeasures(*measures, h);
            else
                h.notes.push_back("PixelSpacing is missing or invalid; 1 mm assumed");
        }
        DicomFrame frame;
        frame.position = readPosition(macroItem(frameItem, shared, DCM_PlanePositionSequence));
        readRescale(macroItem(frameItem, shared, DCM_PixelValueTransformationSequence), frame);
        h.frames.push_back(frame);
    }
}

bool isNonImageSopClass(const std::string& uid) {
    // Segmentations carry pixel data but are labels, not a scalar volume.
    if (uid == UID_SegmentationStorage)
        return true;
    return !uid.empty() && !dcmIsImageStorageSOPClassUID(uid.c_str());
}

std::string sopClassName(const std::string& uid) {
    const char* name = dcmFindNameOfUID(uid.c_str());
    return name ? std::string(name) : uid;
}

// `prefix`: the file was parsed up to its (trailing, uncompressed) pixel
// data only, which is described there; else it was parsed whole.
DicomFileHeader readImageHeader(DcmFileFormat& file, const std::string& path, const PrefixHeader* prefix) {
    DcmDataset& ds = *file.getDataset();
    DicomFileHeader h;
    h.path = path;
    h.sopClassUid = getString(ds, DCM_SOPClassUID);
    if (isNonImageSopClass(h.sopClassUid))
        throw Reject{"not an image (" + sopClassName(h.sopClassUid) + ")"};
    if (!prefix && !ds.tagExists(DCM_PixelData))
        throw Reject{"no pixel data"};
    h.seriesUid = getString(ds, DCM_SeriesInstanceUID);
    if (h.seriesUid.empty())
        throw Reject{"SeriesInstanceUID is missing"};
    h.modality = getString(ds, DCM_Modality);
    h.description = getString(ds, DCM_SeriesDescription);
    h.study = {getString(ds, DCM_PatientName),    getString(ds, DCM_PatientID),
               getString(ds, DCM_PatientBirthDate), getString(ds, DCM_StudyInstanceUID),
               getString(ds, DCM_StudyDate),        getString(ds, DCM_StudyDescription),
               getString(ds, DCM_PatientSex)};
    Sint32 instance = 0;
    if (ds.findAndGetSint32(DCM_InstanceNumber, instance).good())
        h.instanceNumber = instance;
    const DcmXfer xfer(ds.getOriginalXfer());
    h.transferSyntaxUid = xfer.getXferID();
    h.layout = readLayout(ds);
    checkTransferSyntax(xfer, h.layout);
    checkForGdcm(file, h.layout, xfer, path);
    if (prefix && h.layout.encapsulated)
        throw Reject{"compressed pixel data with a defined length"};
    if (prefix)
        checkUncompressedLength(h.layout, prefix->pixelDataLength);
    if (prefix)
        h.pixelDataOffset = prefix->pixelDataOffset;
    else
        checkPixelData(ds, xfer, h.layout, path);
    if (auto padding = getStoredValue(ds, DCM_PixelPaddingValue, h.layout.isSigned)) {
        h.paddingValue = padding;
        h.paddingLimit = getStoredValue(ds, DCM_PixelPaddingRangeLimit, h.layout.isSigned);
    }
    if (ds.tagExists(DCM_PerFrameFunctionalGroupsSequence))
        readEnhancedGeometry(ds, h);
    else
        readClassicGeometry(ds, h);
    return h;
}

// The fast way: header bytes only (see parseHeaderPrefix). Only a clean
// image comes back; anything else is left to the whole-file read, so every
// bad file is judged, and its reason worded, as before.
std::optional<DicomHeaderResult> readHeaderFromPrefix(const std::string& path) {
    std::optional<PrefixHeader> prefix = parseHeaderPrefix(path);
    if (!prefix)
        return std::nullopt;
    OFString mediaClass;
    prefix->file->getMetaInfo()->findAndGetOFString(DCM_MediaStorageSOPClassUID, mediaClass);
    if (mediaClass == UID_MediaStorageDirectoryStorage)
        return std::nullopt;
    DicomHeaderResult result;
    try {
        result.header = readImageHeader(*prefix->file, path, &*prefix);
        result.kind = DicomFileKind::Image;
    } catch (const Reject&) {
        return std::nullopt;
    }
    return result;
}

// The whole file: its bytes checked, then parsed by DCMTK (pixel data left on disk).
DicomHeaderResult readHeaderFromWholeFile(const std::string& path) {
    DicomHeaderResult result;
    if (std::string sniff = sniffFile(path); !sniff.empty()) {
        result.skipReason = sniff;
        return result;
    }
    DcmFileFormat file;
    const OFCondition status = file.loadFile(path.c_str(), EXS_Unknown, EGL_noChange, HeaderReadLimit);
    if (status == EC_StreamNotifyClient) {
        // DCMTK's "I/O suspension or premature end of stream": the file ends early.
        result.skipReason = "truncated DICOM file (ends inside an element)";
        return result;
    }
    if (status.bad()) {
        result.skipReason = std::string("damaged DICOM file (") + status.text() + ")";
        return result;
    }
    OFString mediaClass;
    file.getMetaInfo()->findAndGetOFString(DCM_MediaStorageSOPClassUID, mediaClass);
    if (mediaClass == UID_MediaStorageDirectoryStorage) {
        result.kind = DicomFileKind::DicomDir;
        return result;
    }
    try {
        result.header = readImageHeader(file, path, nullptr);
        result.kind = DicomFileKind::Image;
    } catch (const Reject& reject) {
        result.skipReason = reject.reason;
    }
    return result;
}

} // namespace

DicomHeaderResult readDicomHeader(const std::string& path) {
    quietDicomLogging(); // DCMTK would note the stop at PixelData on stderr
    // DCMTK 3.6.7 itself throws on some damaged values (std::out_of_range from
    // DcmByteString::verify, found by fuzz_dicomdir): a skip, never an escape.
    try {
        if (std::optional<DicomHeaderResult> fast = readHeaderFromPrefix(path))
            return std::move(*fast);
        return readHeaderFromWholeFile(path);
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const std::exception& e) {
        DicomHeaderResult result;
        result.skipReason = std::string("damaged DICOM file (") + e.what() + ")";
        return result;
    }
}

} // namespace fovea
