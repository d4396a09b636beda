#pragma once

#include "DicomHeader.h"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace fovea {

// JPEG 2000 is not in free DCMTK; GDCM (with OpenJPEG) decodes it.
bool isJpeg2000TransferSyntax(const std::string& transferSyntaxUid);

// Decodes one frame through GDCM's region reader (only that frame, straight
// into `buffer`, layout.bytesPerFrame() bytes of native-endian words).
// Throws InputError naming the file.
void decodeJpeg2000Frame(const DicomFileHeader& file, int frame, void* buffer);

// The size of a JPEG 2000 code stream, from its SIZ marker segment: what
// GDCM decodes into a buffer sized from the DICOM header. None when `bytes`
// (a fragment) does not start a code stream within its first bytes.
struct Jpeg2000Size {
    int64_t width = 0, height = 0;
    int components = 0, maxPrecision = 0; // bits
    bool subsampled = false;               // some component not 1:1
    bool valid = true;                     // the segment is whole and its sizes positive
};
std::optional<Jpeg2000Size> readJpeg2000Size(const uint8_t* bytes, size_t size);

// Rewrites a DICOM file in place as JPEG 2000 lossless (test-data writer).
void recompressAsJpeg2000(const std::string& path);

} // namespace fovea
