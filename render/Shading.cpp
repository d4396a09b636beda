#include "Shading.h"

#include <algorithm>
#include <cmath>

namespace fovea {

double gradientOpacityAt(const std::vector<std::pair<double, double>>& p, double magnitude) {
    if (p.empty())
        return 1.0;
    if (magnitude <= p.front().first)
        return p.front().second;
    for (size_t i = 1; i < p.size(); ++i)
        if (magnitude <= p[i].first) {
            const double span = p[i].first - p[i - 1].first;
            const double t = span > 0 ? (magnitude - p[i - 1].first) / span : 1.0;
            return p[i - 1].second + t * (p[i].second - p[i - 1].second);
        }
    return p.back().second;
}

ShadingFrame shadingFrame(const Shading& s, const Camera& camera, const Mat3& direction, Vec3 spacing,
                          double storedRange, double valueScale) {
    ShadingFrame f;
    f.lit = s.enabled;
    f.gradientOpacity = s.gradientOpacity;
    f.valueScale = valueScale;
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
    if (f.lit) {
        out.diffuseFactor = f.ambient + f.diffuse * (ramp * cosine + (1.0 - ramp));
        out.specular = f.specular * ramp * std::pow(cosine, f.specularPower);
    }
    out.opacityFactor = gradientOpacityAt(f.gradientOpacity, magnitude * f.valueScale);
    return out;
}

} // namespace fovea
