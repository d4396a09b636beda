#pragma once

#include <optional>
#include <string_view>

namespace fovea {

// How a ray's samples become its pixel (docs/DESIGN.md, "Projection
// modes"). Composite is the emission-absorption model; the projections map
// one value of the ray, its maximum, minimum or mean, once through the TF
// (its colour at its opacity, uncorrected for the step) over the background,
// as VTK's blend modes do.
enum class Blend {
    Composite,
    Mip,     // maximum intensity projection
    MinIp,   // minimum intensity projection
    Average, // mean intensity along the ray inside the volume
};

// "composite", "mip", "minip", "average".
const char* blendName(Blend blend);
std::optional<Blend> blendFromName(std::string_view name);
inline bool isProjection(Blend blend) { return blend != Blend::Composite; }

// A value computed from voxels no higher than a block's maximum may exceed
// it by the trilinear lerps' rounding (a few ulps of 32767: under 0.03); a
// projection skips a block only when it stays this far (in stored units)
// from what could change the pixel.
inline constexpr float ProjectionSkipMargin = 0.125f;

} // namespace fovea
