#pragma once

#include "Volume.h"

#include <string>
#include <vector>

namespace fovea {

enum class DicomTransferSyntax {
    ExplicitLittle, ImplicitLittle, ExplicitBig, JpegLossless, JpegLsLossless, Rle,
    Jpeg2000Lossless, // encoded by GDCM (free DCMTK has no JPEG 2000 codec)
};

inline constexpr DicomTransferSyntax AllDicomTransferSyntaxes[] = {
    DicomTransferSyntax::ExplicitLittle, DicomTransferSyntax::ImplicitLittle, DicomTransferSyntax::ExplicitBig,
    DicomTransferSyntax::JpegLossless,   DicomTransferSyntax::JpegLsLossless, DicomTransferSyntax::Rle,
    DicomTransferSyntax::Jpeg2000Lossless};

std::string transferSyntaxName(DicomTransferSyntax syntax);
std::string transferSyntaxUid(DicomTransferSyntax syntax);

enum class DicomPixelStorage {
    Signed16,          // PixelRepresentation 1, 16 bits, slope 1, intercept 0
    Unsigned12Masked,  // unsigned 12 of 16 bits, intercept = the volume's minimum, junk in the top 4 bits
                       // (uncompressed syntaxes only: codecs keep BitsStored bits), exercising masking
    Unsigned16,        // PixelRepresentation 0, all 16 bits (0..65535), as MR scanners write them:
                       // word = (value - rescaleIntercept) / rescaleSlope, which must be a whole 16-bit number
};

enum class DicomModality {
    CT, // CT Image Storage, or Enhanced CT Image Storage (multiFrame)
    MR, // MR Image Storage, or Enhanced MR Image Storage (multiFrame)
};

struct DicomWriteOptions {
    DicomTransferSyntax syntax = DicomTransferSyntax::ExplicitLittle;
    DicomPixelStorage storage = DicomPixelStorage::Signed16;
    std::string seriesUid;          // empty: a new UID
    std::string description = "Fovea phantom";
    // The patient and study the series belongs to (test data only: never a real patient).
    std::string patientName = "Phantom^Fovea";
    std::string patientId = "FOVEA-PHANTOM";
    std::string patientBirthDate;   // YYYYMMDD, or empty
    std::string studyUid;           // empty: a new UID
    std::string studyDate;          // YYYYMMDD, or empty
    std::string studyDescription;
    int seriesNumber = 1;
    std::string fileNamePrefix = "ct"; // lets several series share a folder
    bool shuffleFileNames = false;  // file names in a (seeded) random order, not slice order
    unsigned shuffleSeed = 1;
    int omitSlice = -1;             // leave this slice out: a missing slice
    double gantryTiltDegrees = 0;   // slice positions drift along the column axis
    bool multiFrame = false;        // one Enhanced CT/MR Image object instead of one file per slice
    DicomModality modality = DicomModality::CT;
    // Unsigned16 only: the modality rescale. CT writes it always (RescaleType HU); classic MR only
    // when it is not the identity (RescaleType US), as scanners do; Enhanced MR always, in a Pixel
    // Value Transformation functional group, beside a Real World Value Mapping of the same values.
    double rescaleSlope = 1.0, rescaleIntercept = 0.0;
    bool perFrameRescale = false;   // Enhanced objects: the rescale in every per-frame group, not the shared one
};

// Writes a volume (int16 under its value map; for the default storage,
// integral values expected: a phantom in HU) as a real DICOM CT or MR series
// with DCMTK, geometry from the volume's origin, spacing and direction. For
// tests and benchmarks; never writes patient data. Returns the files
// written. Throws InputError, also when a value cannot be stored exactly.
std::vector<std::string> writeDicomSeries(const Volume& volume, const std::string& folder,
                                          const DicomWriteOptions& options = {});

} // namespace fovea
