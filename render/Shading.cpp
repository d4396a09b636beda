#include "Shading.h"

#include <algorithm>
#include <cmath>

namespace fovea {

ShadingFrame shadingFrame(const Shading& s, const Camera& camera, const Mat3& direction, Vec3 spacing,
                          double storedRange) {
    ShadingFrame f;
    f.ambient = s.ambient;
    f.diffuse = s.diffuse;
    f.specular = s.specular;
    f.specularPower = s.specularPower;
    // VTK's default light: a headlight, directional along the view direction.
    const Vec3 toCamera = normalized(camera.position - camera.focalPoint);
    f.light = direction.transposed() * toCamera;
    f.inverseSpacing = {1.0 / spacing.x, 1.0 / spacing.y, 1.0 / spacing.z};
    const double finest = std::min({spacing.x, spacing.y, spacing.z});
    const double flat = FlatGradientFraction * storedRange / finest;
    f.inverseFlat = flat > 0 ? 1.0 / flat : 0.0;
    return f;
}

ShadeFactors shadeFromGradient(const ShadingFrame& f, Vec3 g) {
    const Vec3 mm{g.x * f.inverseSpacing.x, g.y * f.inverseSpacing.y, g.z * f.inverseSpacing.z};
    const double magnitude = norm(mm);
    const double ramp = std::min(magnitude * f.inverseFlat, 1.0);
    const double cosine = magnitude > 0 ? std::min(std::abs(dot(mm, f.light)) / magnitude, 1.0) : 0.0;
    ShadeFactors out;
    out.diffuseFactor = f.ambient + f.diffuse * (ramp * cosine + (1.0 - ramp));
    out.specular = f.specular * ramp * std::pow(cosine, f.specularPower);
    return out;
}

} // namespace fovea
