#pragma once

#include "DicomScan.h"
#include "Volume.h"
#include "VolumeCache.h"

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace fovea {

struct DicomVolume {
    Volume volume;
    std::vector<std::string> warnings;
    std::string seriesUid;
    std::string modality; // the series' Modality (0008,0060): "CT", "MR", ...
    std::string description; // SeriesDescription
    DicomStudyInfo study;    // the patient and study of its first file
    double sliceThickness = 0; // SliceThickness of its first file (0: not given)
    std::vector<std::string> slicePaths; // per z index, the file it came from (an interpolated slice: the one below)
    CacheUse cache = CacheUse::None; // beyond the memory budget: decoded into, or mapped from, the volume cache
};

// Called from decoding threads (so it must be thread-safe) after each slice.
using LoadProgress = SliceProgress;

// What names a series in the volume cache: its UID and every file's identity.
std::string seriesIdentity(const DicomSeries& series);

// Decodes a scanned series slice by slice, in parallel, straight into the
// Volume's buffer (beyond the memory budget, into the volume cache, or
// maps what an earlier load of the same files cached there). CT in HU (integral rescale that fits int16) is stored
// exactly with the identity map; other data gets the map that preserves its
// range (exact where 16 bits allow, else quantised with a warning).
// Throws InputError naming the file on bad pixel data, "loading was
// cancelled" when *cancel becomes true, or when the voxels cannot fit in RAM.
DicomVolume loadDicomSeries(const DicomSeries& series, const LoadProgress& progress = {},
                            const std::atomic<bool>* cancel = nullptr);

// scanDicom + chooseSeries + loadDicomSeries, with one-line errors naming
// `path` when nothing (or not the named series) can be loaded.
DicomVolume openDicom(const std::string& path, const std::string& seriesUid = {},
                      const LoadProgress& progress = {}, const std::atomic<bool>* cancel = nullptr);

// The one-line reason a scan yielded nothing loadable.
std::string nothingLoadableMessage(const std::string& path, const DicomScan& scan, const std::string& seriesUid);

} // namespace fovea
