#pragma once

#include "DicomHeader.h"

#include <string>

namespace fovea {

// JPEG 2000 is not in free DCMTK; GDCM (with OpenJPEG) decodes it.
bool isJpeg2000TransferSyntax(const std::string& transferSyntaxUid);

// Decodes one frame through GDCM's region reader (only that frame, straight
// into `buffer`, layout.bytesPerFrame() bytes of native-endian words).
// Throws InputError naming the file.
void decodeJpeg2000Frame(const DicomFileHeader& file, int frame, void* buffer);

// Rewrites a DICOM file in place as JPEG 2000 lossless (test-data writer).
void recompressAsJpeg2000(const std::string& path);

} // namespace fovea
