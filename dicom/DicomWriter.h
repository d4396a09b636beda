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
};

struct DicomWriteOptions {
    DicomTransferSyntax syntax = DicomTransferSyntax::ExplicitLittle;
    DicomPixelStorage storage = DicomPixelStorage::Signed16;
    std::string seriesUid;          // empty: a new UID
    std::string description = "Fovea phantom";
    int seriesNumber = 1;
    std::string fileNamePrefix = "ct"; // lets several series share a folder
    bool shuffleFileNames = false;  // file names in a (seeded) random order, not slice order
    unsigned shuffleSeed = 1;
    int omitSlice = -1;             // leave this slice out: a missing slice
    double gantryTiltDegrees = 0;   // slice positions drift along the column axis
    bool multiFrame = false;        // one Enhanced CT Image object instead of one file per slice
};

// Writes a volume (int16 under its value map, integral values expected: a
// phantom in HU) as a real DICOM CT series with DCMTK, geometry from the
// volume's origin, spacing and direction. For tests and benchmarks; never
// writes patient data. Returns the files written. Throws InputError.
std::vector<std::string> writeDicomSeries(const Volume& volume, const std::string& folder,
                                          const DicomWriteOptions& options = {});

} // namespace fovea
