#include "RayFootprint.h"

#include <array>
#include <cmath>
#include <vector>

namespace fovea {
namespace {

// A half-space n . p >= offset.
struct HalfSpace {
    Vec3 n;
    double offset;
    double distance(Vec3 p) const { return dot(n, p) - offset; }
};

// Sutherland-Hodgman: the part of a convex polygon inside `h`.
std::vector<Vec3> clip(const std::vector<Vec3>& polygon, const HalfSpace& h) {
    std::vector<Vec3> out;
    for (size_t i = 0; i < polygon.size(); ++i) {
        const Vec3 a = polygon[i], b = polygon[(i + 1) % polygon.size()];
        const double da = h.distance(a), db = h.distance(b);
        if (da >= 0)
            out.push_back(a);
        if ((da >= 0) != (db >= 0))
            out.push_back(a + (da / (da - db)) * (b - a));
    }
    return out;
}

// The view's rays through the rectangle bound a pyramid with its apex at
// the camera (a prism for a parallel camera), in front of the camera.
std::vector<HalfSpace> frustum(const Camera& camera, int width, int height, PixelRect r) {
    const ViewRays rays(camera, width, height);
    const double x0 = r.x, y0 = r.y, x1 = double(r.x) + r.width, y1 = double(r.y) + r.height;
    const std::array<Ray, 4> corner = {rays.through(x0, y0), rays.through(x1, y0),
                                       rays.through(x1, y1), rays.through(x0, y1)};
    const Ray centre = rays.through(0.5 * (x0 + x1), 0.5 * (y0 + y1));
    const Vec3 inside = centre.origin + centre.direction;
    std::vector<HalfSpace> planes;
    for (int i = 0; i < 4; ++i) {
        const Ray& a = corner[size_t(i)];
        const Ray& b = corner[size_t((i + 1) % 4)];
        const Vec3 n = camera.parallel ? cross(b.origin - a.origin, a.direction)
                                       : cross(a.direction, b.direction);
        HalfSpace h{n, dot(n, a.origin)};
        if (h.distance(inside) < 0)
            h = {-n, -h.offset};
        planes.push_back(h);
    }
    const Vec3 forward = rays.forward();
    planes.push_back({forward, dot(forward, camera.position)});
    return planes;
}

Vec3 worldOf(const VolumeGeometry& g, Vec3 ijk) {
    return g.origin +
           g.direction * Vec3{ijk.x * g.spacing.x, ijk.y * g.spacing.y, ijk.z * g.spacing.z};
}

} // namespace

IndexBox rayFootprint(const Camera& camera, int width, int height, PixelRect pixels,
                      const VolumeGeometry& g) {
    const Dims d = g.dims;
    if (d.x < 1 || d.y < 1 || d.z < 1 || pixels.width < 1 || pixels.height < 1 || width < 1 ||
        height < 1)
        return {};
    const std::vector<HalfSpace> planes = frustum(camera, width, height, pixels);
    // Every vertex of (frustum & box) lies on a face of the box, or is the
    // apex: the clipped faces' vertices and the apex bound it.
    const double n[3] = {double(d.x - 1), double(d.y - 1), double(d.z - 1)};
    std::vector<Vec3> points;
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            std::vector<Vec3> face;
            for (const auto& [a, b] :
                 std::array<std::array<int, 2>, 4>{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}}) {
                Vec3 ijk;
                ijk[axis] = side * n[axis];
                ijk[u] = a * n[u];
                ijk[v] = b * n[v];
                face.push_back(worldOf(g, ijk));
            }
            for (const HalfSpace& h : planes)
                face = clip(face, h);
            points.insert(points.end(), face.begin(), face.end());
        }
    // World to index: D^T (p - origin) / spacing.
    auto toIndex = [&](Vec3 p) {
        const Vec3 rel = p - g.origin;
        Vec3 out;
        for (int r = 0; r < 3; ++r)
            out[r] = (g.direction.m[0][r] * rel.x + g.direction.m[1][r] * rel.y +
                      g.direction.m[2][r] * rel.z) /
                     g.spacing[r];
        return out;
    };
    if (!camera.parallel) {
        const Vec3 apex = toIndex(camera.position);
        if (apex.x >= 0 && apex.x <= n[0] && apex.y >= 0 && apex.y <= n[1] && apex.z >= 0 &&
            apex.z <= n[2])
            points.push_back(camera.position);
    }
    if (points.empty())
        return {};
    IndexBox box{{INT64_MAX, INT64_MAX, INT64_MAX}, {INT64_MIN, INT64_MIN, INT64_MIN}};
    for (const Vec3& p : points) {
        const Vec3 q = toIndex(p);
        for (int a = 0; a < 3; ++a) {
            if (!std::isfinite(q[a]))
                return IndexBox::whole(d);
            box.lo[a] = std::min(box.lo[a], int64_t(std::floor(q[a])) - FootprintApron);
            box.hi[a] = std::max(box.hi[a], int64_t(std::ceil(q[a])) + FootprintApron);
        }
    }
    const int64_t last[3] = {d.x - 1, d.y - 1, d.z - 1};
    for (int a = 0; a < 3; ++a) {
        box.lo[a] = std::clamp<int64_t>(box.lo[a], 0, last[a]);
        box.hi[a] = std::clamp<int64_t>(box.hi[a], 0, last[a]);
    }
    return box;
}

} // namespace fovea
