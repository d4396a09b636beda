#pragma once

#include "Volume.h"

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

// Builds the phantom deterministically (same bytes on every run and thread
// count), slices in parallel. Returns an empty volume if cancelled.
Volume makePhantom(PhantomSize size, const std::atomic<bool>* cancel = nullptr);

} // namespace fovea
