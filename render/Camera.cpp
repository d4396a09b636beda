#include "Camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fovea {

Camera resetCamera(const double bounds[6], double aspect, Camera camera) {
    // Mirrors vtkRenderer::ResetCamera: keep the view plane normal, fit the
    // bounding sphere into the view angle.
    const Vec3 normal = -camera.directionOfProjection();
    const Vec3 centre{0.5 * (bounds[0] + bounds[1]), 0.5 * (bounds[2] + bounds[3]),
                      0.5 * (bounds[4] + bounds[5])};
    double radius = (bounds[1] - bounds[0]) * (bounds[1] - bounds[0]) +
                    (bounds[3] - bounds[2]) * (bounds[3] - bounds[2]) +
                    (bounds[5] - bounds[4]) * (bounds[5] - bounds[4]);
    radius = radius == 0 ? 1.0 : radius;
    radius = std::sqrt(radius) * 0.5;

    double angle = camera.viewAngle * std::numbers::pi / 180.0;
    double parallelScale = radius;
    if (aspect < 1.0) {
        angle = 2.0 * std::atan(std::tan(angle * 0.5) * aspect);
        parallelScale /= aspect;
    }
    const double distance = radius / std::sin(angle * 0.5);
    if (std::abs(dot(normalized(camera.viewUp), normal)) > 0.999)
        camera.viewUp = {-camera.viewUp.z, camera.viewUp.x, camera.viewUp.y};
    camera.focalPoint = centre;
    camera.position = centre + distance * normal;
    camera.parallelScale = parallelScale;
    return camera;
}

ViewRays::ViewRays(const Camera& camera, int width, int height) : m_camera(camera) {
    const Vec3 forward = camera.directionOfProjection();
    const Vec3 right = normalized(cross(forward, camera.viewUp));
    const Vec3 up = cross(right, forward);
    const double aspect = height > 0 ? double(width) / double(height) : 1.0;
    const double halfHeight = camera.parallel
                                  ? camera.parallelScale
                                  : std::tan(0.5 * camera.viewAngle * std::numbers::pi / 180.0);
    // Per pixel only multiply-adds: offset(px, py) = corner + px * xStep - py * yStep.
    m_forward = forward;
    m_xStep = (2.0 * halfHeight * aspect / std::max(width, 1)) * right;
    m_yStep = (2.0 * halfHeight / std::max(height, 1)) * up;
    m_corner = (halfHeight * up) - ((halfHeight * aspect) * right);
}

Ray ViewRays::through(double px, double py) const {
    const Vec3 offset = m_corner + px * m_xStep - py * m_yStep;
    if (m_camera.parallel)
        return {m_camera.position + offset, m_forward};
    return {m_camera.position, normalized(m_forward + offset)};
}

std::optional<std::array<double, 2>> ViewRays::project(Vec3 point) const {
    const Vec3 q = point - m_camera.position;
    const double depth = dot(q, m_forward);
    Vec3 offset;
    if (m_camera.parallel) {
        offset = q - depth * m_forward;
    } else {
        if (!(depth > 0))
            return std::nullopt;
        offset = (1.0 / depth) * q - m_forward;
    }
    const Vec3 fromCorner = offset - m_corner;
    return std::array<double, 2>{dot(fromCorner, m_xStep) / dot(m_xStep, m_xStep),
                                 -dot(fromCorner, m_yStep) / dot(m_yStep, m_yStep)};
}

} // namespace fovea

namespace fovea {
namespace {

// Rodrigues rotation of v about a unit axis.
Vec3 rotate(Vec3 v, Vec3 axis, double degrees) {
    const double a = degrees * std::numbers::pi / 180.0;
    const double c = std::cos(a), s = std::sin(a);
    return c * v + s * cross(axis, v) + ((1 - c) * dot(axis, v)) * axis;
}

} // namespace

void azimuth(Camera& camera, double degrees) {
    const Vec3 axis = normalized(camera.viewUp);
    camera.position = camera.focalPoint + rotate(camera.position - camera.focalPoint, axis, degrees);
}

void elevation(Camera& camera, double degrees) {
    const Vec3 axis = normalized(cross(camera.directionOfProjection(), camera.viewUp));
    camera.position = camera.focalPoint + rotate(camera.position - camera.focalPoint, -axis, degrees);
}

void dolly(Camera& camera, double factor) {
    if (!(factor > 0))
        return;
    if (camera.parallel) {
        camera.parallelScale /= factor;
        return;
    }
    camera.position = camera.focalPoint + (1.0 / factor) * (camera.position - camera.focalPoint);
}

void pan(Camera& camera, double dxPixels, double dyPixels, int viewHeight) {
    const Vec3 forward = camera.directionOfProjection();
    const Vec3 right = normalized(cross(forward, camera.viewUp));
    const Vec3 up = cross(right, forward);
    const double halfHeight =
        camera.parallel ? camera.parallelScale
                        : norm(camera.focalPoint - camera.position) *
                              std::tan(0.5 * camera.viewAngle * std::numbers::pi / 180.0);
    const double mmPerPixel = 2.0 * halfHeight / std::max(viewHeight, 1);
    const Vec3 motion = (-dxPixels * mmPerPixel) * right + (dyPixels * mmPerPixel) * up;
    camera.position = camera.position + motion;
    camera.focalPoint = camera.focalPoint + motion;
}

void orthogonalizeViewUp(Camera& camera) {
    const Vec3 forward = camera.directionOfProjection();
    const Vec3 right = normalized(cross(forward, camera.viewUp));
    camera.viewUp = cross(right, forward);
}

} // namespace fovea
