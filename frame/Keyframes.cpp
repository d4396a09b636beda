#include "Keyframes.h"

#include <algorithm>
#include <cmath>

namespace fovea {
namespace {

double lerp(double a, double b, double t) {
    return a + (b - a) * t;
}

Vec3 lerp(Vec3 a, Vec3 b, double t) {
    return {lerp(a.x, b.x, t), lerp(a.y, b.y, t), lerp(a.z, b.z, t)};
}

Rgb lerp(Rgb a, Rgb b, double t) {
    return {lerp(a.r, b.r, t), lerp(a.g, b.g, t), lerp(a.b, b.b, t)};
}

// Spherical interpolation of unit vectors; `fallbackAxis` (orthogonal to
// `a`) is the turn's axis when a and b are opposite.
Vec3 slerp(Vec3 a, Vec3 b, double t, Vec3 fallbackAxis) {
    const double cosine = std::clamp(dot(a, b), -1.0, 1.0);
    const double angle = std::acos(cosine);
    if (angle < 1e-9)
        return normalized(lerp(a, b, t));
    Vec3 towards = b - cosine * a; // b's part orthogonal to a
    if (norm(towards) < 1e-9)      // opposite: any orthogonal axis is a shortest turn
        towards = cross(fallbackAxis, a);
    towards = normalized(towards);
    return std::cos(angle * t) * a + std::sin(angle * t) * towards;
}

} // namespace

Camera interpolateCamera(const Camera& a, const Camera& b, double t) {
    if (t <= 0)
        return a;
    if (t >= 1)
        return b;
    const Vec3 offsetA = a.position - a.focalPoint, offsetB = b.position - b.focalPoint;
    const Vec3 dirA = normalized(offsetA), dirB = normalized(offsetB);
    Camera c = a;
    c.focalPoint = lerp(a.focalPoint, b.focalPoint, t);
    const Vec3 dir = slerp(dirA, dirB, t, normalized(a.viewUp));
    c.position = c.focalPoint + lerp(norm(offsetA), norm(offsetB), t) * dir;
    const Vec3 up = slerp(normalized(a.viewUp), normalized(b.viewUp), t, dirA);
    c.viewUp = normalized(up - dot(up, dir) * dir);
    c.viewAngle = lerp(a.viewAngle, b.viewAngle, t);
    c.parallelScale = lerp(a.parallelScale, b.parallelScale, t);
    return c;
}

TransferFunction blendTransferFunctions(const TransferFunction& a, const TransferFunction& b,
                                        double t) {
    if (t <= 0)
        return a;
    if (t >= 1)
        return b;
    if (a.windowLevel() && b.windowLevel())
        return TransferFunction::fromWindowLevel(
            {lerp(a.windowLevel()->level, b.windowLevel()->level, t),
             lerp(a.windowLevel()->width, b.windowLevel()->width, t)});
    std::vector<double> values;
    for (const auto& p : a.opacityPoints())
        values.push_back(p.value);
    for (const auto& p : b.opacityPoints())
        values.push_back(p.value);
    std::vector<double> colorValues;
    for (const auto& p : a.colorPoints())
        colorValues.push_back(p.value);
    for (const auto& p : b.colorPoints())
        colorValues.push_back(p.value);
    for (auto* list : {&values, &colorValues}) {
        std::sort(list->begin(), list->end());
        list->erase(std::unique(list->begin(), list->end()), list->end());
    }
    std::vector<TransferFunction::OpacityPoint> opacity;
    for (double v : values)
        opacity.push_back({v, lerp(a.opacityAt(v), b.opacityAt(v), t)});
    std::vector<TransferFunction::ColorPoint> color;
    for (double v : colorValues)
        color.push_back({v, lerp(a.colorAt(v), b.colorAt(v), t)});
    return TransferFunction(std::move(opacity), std::move(color));
}

Scene interpolateScene(const Scene& a, const Scene& b, double t) {
    if (t >= 1)
        return b;
    Scene s = a;
    if (t <= 0)
        return s;
    s.camera = interpolateCamera(*a.camera, *b.camera, t);
    s.tf = blendTransferFunctions(a.tf, b.tf, t);
    if (a.lensTf || b.lensTf)
        s.lensTf = blendTransferFunctions(a.lensTfOrPrimary(), b.lensTfOrPrimary(), t);
    if (a.roi && b.roi) {
        const auto mix = [t](int p, int q) { return int(std::lround(lerp(p, q, t))); };
        s.roi = PixelRect{mix(a.roi->x, b.roi->x), mix(a.roi->y, b.roi->y),
                          mix(a.roi->width, b.roi->width), mix(a.roi->height, b.roi->height)};
    }
    s.background = lerp(a.background, b.background, t);
    s.opacityUnitDistance = lerp(a.opacityUnitDistance, b.opacityUnitDistance, t);
    return s;
}

QString keyframeMismatch(const std::vector<Scene>& keys) {
    if (keys.size() < 2)
        return QStringLiteral("an animation needs at least two keyframe scenes");
    const Scene& first = keys.front();
    for (size_t i = 0; i < keys.size(); ++i) {
        const Scene& k = keys[i];
        const QString which = QStringLiteral("keyframe %1").arg(i + 1);
        if (!k.camera)
            return which + QStringLiteral(" has no camera");
        if (k.volume != first.volume || k.series != first.series)
            return which + QStringLiteral(" shows %1, keyframe 1 %2: one movie shows one volume")
                               .arg(k.volume, first.volume);
        if (k.viewportWidth != first.viewportWidth || k.viewportHeight != first.viewportHeight)
            return which + QStringLiteral(" is %1x%2 pixels, keyframe 1 %3x%4: a movie's frames "
                                          "are of one size")
                               .arg(k.viewportWidth)
                               .arg(k.viewportHeight)
                               .arg(first.viewportWidth)
                               .arg(first.viewportHeight);
    }
    return {};
}

std::vector<Scene> keyframeScenes(const std::vector<Scene>& keys, int frames) {
    std::vector<Scene> scenes;
    if (keys.size() < 2 || frames < 2)
        return scenes;
    const double segments = double(keys.size() - 1);
    for (int i = 0; i < frames; ++i) {
        const double s = segments * i / (frames - 1);
        const size_t k = std::min(size_t(s), keys.size() - 2);
        scenes.push_back(interpolateScene(keys[k], keys[k + 1], s - double(k)));
    }
    return scenes;
}

std::vector<Scene> orbitScenes(const Scene& scene, int frames) {
    std::vector<Scene> scenes;
    for (int i = 0; i < frames; ++i) {
        Scene turned = scene;
        azimuth(*turned.camera, 360.0 * i / frames);
        scenes.push_back(std::move(turned));
    }
    return scenes;
}

} // namespace fovea
