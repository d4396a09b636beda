#pragma once

#include <cstdint>
#include <string>

namespace fovea {

// A rendering as DICOM Secondary Capture, so that it can go into the
// patient's record next to its source series (DESIGN.md, "Export").
struct SecondaryCapture {
    // One image file of the source series: its Patient and General Study
    // modules (and character set) are copied, so the capture joins that
    // patient's study; the file is checked as the header scan checks it.
    std::string sourceFile;
    // (0008,2111): what the picture shows ("Fovea volume rendering: hybrid,
    // composite, TF CT Bone, crop …").
    std::string derivation;
    std::string seriesDescription = "Fovea rendering";
    int seriesNumber = 9001;
    std::string seriesUid;           // empty: a new one (newSeriesUid)
    int instanceNumber = 1;          // its place in the series: a movie as single frames
    bool burnedInAnnotation = false; // the pixels carry the patient's name
    // More than one: a Multi-frame True Color Secondary Capture (a movie),
    // its frames this many ms apart.
    int frames = 1;
    double frameTimeMs = 40;
};

// Writes `rgb` (capture.frames frames of width x height, 3 bytes a pixel,
// rows top first, no padding) as one Secondary Capture Image Storage object
// (RGB, 8 bits, explicit little endian), or for several frames one
// Multi-frame True Color Secondary Capture object, to `path`, atomically. Throws InputError naming
// the source or the file when either fails. Returns the SOP Instance UID.
// A new Series Instance UID, for captures that share one series.
std::string newSeriesUid();

std::string writeSecondaryCapture(const SecondaryCapture& capture, const uint8_t* rgb, int width,
                                  int height, const std::string& path);

} // namespace fovea
