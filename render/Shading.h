#pragma once

// Gradient shading of DESIGN.md's optical model ("Shading"): VTK's volume
// shading, so that a scene means the same in Fovea and in VTK's mappers.

#include "Camera.h"
#include "Vec3.h"
#include "Volume.h"

#include <utility>
#include <vector>

namespace fovea {

// The parameters of a scene's "shading" block (VTK's defaults).
struct Shading {
    bool enabled = false;
    double ambient = 0.1, diffuse = 0.7, specular = 0.2, specularPower = 10;
    // VTK's gradient opacity: a factor on each sample's opacity, piecewise
    // linear over the gradient magnitude in TF value units per mm (HU/mm
    // for CT), clamped beyond the ends; (magnitude, factor) by magnitude.
    // Empty: off. It applies whether or not `enabled` lights the colours.
    std::vector<std::pair<double, double>> gradientOpacity;
    bool needsGradient() const { return enabled || !gradientOpacity.empty(); }
    friend bool operator==(const Shading&, const Shading&) = default;
};

// The gradient-opacity factor at a magnitude (1 when there are no points).
double gradientOpacityAt(const std::vector<std::pair<double, double>>& points, double magnitude);

// A sample whose value changes by less than this fraction of the volume's
// stored range per millimetre of its finest spacing is (partly) flat: its
// normal is blended toward one facing the light (see shadeFromGradient).
inline constexpr double FlatGradientFraction = 1e-3;

// One frame's shading in a volume's index frame: the headlight's direction
// (toward the camera) as index-frame components, the spacing to turn index
// differences into millimetres, and the flat threshold.
struct ShadingFrame {
    bool lit = true; // false: only gradient opacity, the colours as they are
    double ambient = 0, diffuse = 0, specular = 0, specularPower = 1;
    std::vector<std::pair<double, double>> gradientOpacity;
    double valueScale = 1; // |the value map's slope|: stored units to TF units
    Vec3 light;          // D^T l: the unit light direction in the volume's axes
    Vec3 inverseSpacing; // 1 / spacing per axis
    double inverseFlat = 0; // 1 / the flat threshold, in mm per stored unit
};
// `storedRange`: the stored values' max - min (0, a constant volume: all flat).
ShadingFrame shadingFrame(const Shading& shading, const Camera& camera, const Mat3& direction, Vec3 spacing,
                          double storedRange, double valueScale = 1);
inline ShadingFrame shadingFrame(const Shading& shading, const Camera& camera, const Volume& volume,
                                 double storedRange) {
    return shadingFrame(shading, camera, volume.direction, volume.spacing, storedRange,
                        std::abs(volume.valueMap.scale));
}

// What shading does to a sample: colour = tf_colour * diffuseFactor + specular.
struct ShadeFactors {
    double diffuseFactor = 1, specular = 0, opacityFactor = 1;
};
// The model in double precision, from a gradient in stored units per index
// step along each axis (the reference renderer's and the tests' ground truth).
ShadeFactors shadeFromGradient(const ShadingFrame& frame, Vec3 indexGradient);

} // namespace fovea
