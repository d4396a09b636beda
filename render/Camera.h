#pragma once

#include "Vec3.h"

#include <array>
#include <optional>

namespace fovea {

// vtkCamera semantics: position, focal point, view-up, vertical view angle in
// degrees, perspective or parallel projection (parallelScale = half the view
// height in mm).
struct Camera {
    Vec3 position{0, 0, 1};
    Vec3 focalPoint{0, 0, 0};
    Vec3 viewUp{0, 1, 0};
    double viewAngle = 30.0;
    bool parallel = false;
    double parallelScale = 1.0;

    Vec3 directionOfProjection() const { return normalized(focalPoint - position); }
    friend bool operator==(const Camera&, const Camera&) = default;
};

// A fresh vtkCamera followed by vtkRenderer::ResetCamera(bounds) for a
// viewport of the given aspect (width / height). Bounds: x0,x1,y0,y1,z0,z1.
Camera resetCamera(const double bounds[6], double aspect, Camera camera = {});

struct Ray {
    Vec3 origin;
    Vec3 direction; // unit length
};

// Rays through pixel positions of a viewport. Pixel (x, y) has its centre at
// (x + 0.5, y + 0.5); row 0 is the top of the view (the view-up side).
class ViewRays {
  public:
    ViewRays(const Camera& camera, int width, int height);
    Ray through(double px, double py) const;
    // The view position (px, py) whose ray passes through `point`; none for
    // a point behind a perspective camera.
    std::optional<std::array<double, 2>> project(Vec3 point) const;

    // What through() computes from, for kernels that build many rays at once
    // with the same operations.
    const Camera& camera() const { return m_camera; }
    Vec3 forward() const { return m_forward; }
    Vec3 corner() const { return m_corner; }
    Vec3 xStep() const { return m_xStep; }
    Vec3 yStep() const { return m_yStep; }

  private:
    Camera m_camera;
    Vec3 m_forward;
    Vec3 m_corner;       // offset of the view's top-left corner from the axis
    Vec3 m_xStep, m_yStep; // offset per pixel to the right and down
};

} // namespace fovea

namespace fovea {

// vtkCamera's motions, about the focal point.
void azimuth(Camera& camera, double degrees);   // about the view-up
void elevation(Camera& camera, double degrees); // about the right axis
void dolly(Camera& camera, double factor);      // > 1 moves closer
void orthogonalizeViewUp(Camera& camera);
// Moves position and focal point in the view plane so the scene follows a
// drag of (dx, dy) pixels (right, down) in a view `viewHeight` pixels tall,
// measured at the focal point's depth as vtkInteractorStyleTrackballCamera.
void pan(Camera& camera, double dxPixels, double dyPixels, int viewHeight);

} // namespace fovea
