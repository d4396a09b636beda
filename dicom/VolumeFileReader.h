#pragma once

#include "Volume.h"
#include "VolumeCache.h"

#include <string>
#include <vector>

namespace fovea {

// NRRD, MetaImage and NIfTI through ITK's ImageIO. Orientation is ITK's
// physical space, which is LPS like DICOM.
bool isVolumeFileName(const std::string& path);

struct VolumeFile {
    Volume volume;
    std::vector<std::string> warnings;
    CacheUse cache = CacheUse::None; // beyond the memory budget: written to, or mapped from, the volume cache
};

// Reads straight into the Volume's buffer when the file holds int16;
// other types get the linear value map that keeps their range (DESIGN.md).
// Before allocating, checks the header's data file (VolumeFileHeader.h),
// that the declared size is on disk and that every buffer fits memory
// (MemoryPlan); after reading, the geometry rules of VolumeChecks.h.
// Throws InputError with a one-line reason.
// `progress` hears of the volume cache's checksum pass beyond the budget.
VolumeFile readVolumeFile(const std::string& path, const SliceProgress& progress = {});

} // namespace fovea
