#pragma once

#include "Volume.h"
#include "VolumeCache.h"

#include <atomic>
#include <optional>
#include <string>
#include <string_view>

namespace fovea {

// The built-in CT-like torso phantom of DESIGN.md, in HU.
enum class PhantomSize {
    Tiny,    // 64^3, for tests
    Cenovix, // 512x512x361 at 0.5625 mm, like the paper's renal angio-CT
    Vhf,     // 512x512x1734 at 1 mm, like the Visible Human Female
    Giant,   // 2048x2048x4096 at 0.25 mm (32 GiB): larger than this machine's RAM, for out of core
};

struct PhantomSpec {
    Dims dims;
    Vec3 spacing;
};

PhantomSpec phantomSpec(PhantomSize size);
std::optional<PhantomSize> phantomSizeFromName(std::string_view name);
std::string phantomName(PhantomSize size);

// HU of the tissue classes, shared with the tests that check them.
namespace phantom_hu {
inline constexpr int Air = -1000;
inline constexpr int Lung = -850;
inline constexpr int Fat = -100;
inline constexpr int SoftTissue = 40;
inline constexpr int KidneyMedulla = 60;
inline constexpr int Disc = 80;
inline constexpr int KidneyCortex = 180;
inline constexpr int Trabecular = 300;
inline constexpr int Contrast = 320;
inline constexpr int Rib = 800;
inline constexpr int Cortical = 900;
inline constexpr double NoiseSigma = 12.0;
} // namespace phantom_hu

// Noise-free HU at a patient-space point (mm) of a phantom of the given
// extent; the generator adds deterministic noise of sigma ~12 HU.
int phantomTissueAt(Vec3 p, Vec3 extent);

// The phantom's geometry: centred on the origin, identity direction, HU.
VolumeGeometry phantomGeometry(PhantomSize size);

// Slices z0 .. z0 + count - 1 of the phantom into `out` (x fastest),
// deterministically (the same bytes on every run and thread count), slices
// in parallel. False, `out` partly written, when cancelled.
bool makePhantomSlices(PhantomSize size, int64_t z0, int64_t count, int16_t* out,
                       const std::atomic<bool>* cancel = nullptr);

// What names the phantom's voxels in the volume cache: its name and a
// checksum of its middle slice, so a changed generator gets another key.
std::string phantomIdentity(PhantomSize size);

// Builds the phantom: in memory, or beyond the memory budget in the volume
// cache, reusing what an earlier run cached (`use`, if given, says which).
// Returns an empty volume if cancelled; throws InputError when it fits
// neither memory nor disk.
Volume makePhantom(PhantomSize size, const std::atomic<bool>* cancel = nullptr,
                   CacheUse* use = nullptr, const SliceProgress& progress = {});

} // namespace fovea
