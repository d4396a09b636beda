#pragma once

#include "Vec3.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fovea {

// How the stored pixel words of one file are laid out (PS3.3 C.7.6.3).
struct PixelLayout {
    int rows = 0, columns = 0;
    int bitsAllocated = 0, bitsStored = 0, highBit = 0;
    bool isSigned = false; // PixelRepresentation 1
    int64_t frameCount = 1;
    bool encapsulated = false; // compressed transfer syntax

    int64_t pixelsPerFrame() const { return int64_t(rows) * columns; }
    int64_t bytesPerFrame() const { return pixelsPerFrame() * (bitsAllocated / 8); }
};

// One frame's place in patient space and its modality rescale.
struct DicomFrame {
    Vec3 position; // ImagePositionPatient: centre of the first pixel, LPS mm
    double slope = 1.0, intercept = 0.0;
};

// Who and which study an image belongs to (for the study browser).
struct DicomStudyInfo {
    std::string patientName, patientId, patientBirthDate;
    std::string studyUid, studyDate, studyDescription;
    std::string patientSex; // M, F, O or empty
};

// What a header scan learns about one image file; pixels are read later.
struct DicomFileHeader {
    std::string path;
    std::string sopClassUid, seriesUid, modality, description, transferSyntaxUid;
    int instanceNumber = 0;
    DicomStudyInfo study;
    PixelLayout layout;
    std::optional<int32_t> paddingValue, paddingLimit; // in stored-value space
    Vec3 rowDirection{1, 0, 0}, columnDirection{0, 1, 0};
    double rowSpacing = 1.0;    // PixelSpacing[0]: between rows, along the column direction
    double columnSpacing = 1.0; // PixelSpacing[1]: between columns, along the row direction
    double sliceThickness = 0.0;
    std::vector<DicomFrame> frames;
    // File offset of uncompressed little-endian pixel data that ends the file
    // (checked against the element header there), else -1: read via DCMTK.
    int64_t pixelDataOffset = -1;
    std::vector<std::string> notes; // harmless oddities, reported as series warnings
};

enum class DicomFileKind { Image, DicomDir, Skipped };

struct DicomHeaderResult {
    DicomFileKind kind = DicomFileKind::Skipped;
    DicomFileHeader header;  // valid for Image
    std::string skipReason;  // one line, without the path, for Skipped
};

// Reads the header of one file without loading its pixel data, and checks
// every size and value the pixel decoder will rely on, so that a file that
// passes can be decoded without trusting anything else in it. Files whose
// uncompressed little-endian pixel data ends them are read up to the pixel
// data only (parseHeaderPrefix); all others, and every file that fails
// there, are checked and parsed whole, which gives the reason.
DicomHeaderResult readDicomHeader(const std::string& path);

// Largest accepted frame (rows x columns x bytes); DCMTK frames are
// addressed with 32-bit sizes.
inline constexpr int64_t MaxFrameBytes = int64_t(1) << 31;

} // namespace fovea
