#pragma once

#include "DicomGeometry.h"
#include "DicomHeader.h"

#include <atomic>
#include <string>
#include <vector>

namespace fovea {

struct FrameRef {
    int file = 0;  // index into DicomSeries::files
    int frame = 0; // frame within that file
};

// One stack of images that can be loaded as a volume: one SeriesInstanceUID,
// further split so that every part has one orientation, size and pixel format.
struct DicomSeries {
    std::string uid; // SeriesInstanceUID; further parts of a split series get ":2", ":3", ...
    std::string modality, description;
    std::vector<DicomFileHeader> files;
    std::vector<FrameRef> frames; // StackSlice::frame indexes this
    StackGeometry geometry;
    std::vector<std::string> warnings; // geometry, split and per-file notes

    int64_t voxelCount() const { return geometry.dims.x * geometry.dims.y * geometry.dims.z; }
};

struct SkippedFile {
    std::string path;
    std::string reason;
};

struct DicomScan {
    std::vector<DicomSeries> series;
    std::vector<SkippedFile> skipped;
};

// Finds the image series in a DICOM file, a folder (recursively) or a
// DICOMDIR, reading headers only. Never throws for bad files: they are listed
// in `skipped` with the reason. Throws InputError when `path` does not exist.
DicomScan scanDicom(const std::string& path, const std::atomic<bool>* cancel = nullptr);

// The series named by `uid`, else (uid empty) the one with the most slices,
// ties broken by voxel count. Null when there is none (or no such uid).
const DicomSeries* chooseSeries(const DicomScan& scan, const std::string& uid);

// Whether `path` names a DICOMDIR file or a file that DCMTK reads as one.
bool isDicomDirPath(const std::string& path);

} // namespace fovea
