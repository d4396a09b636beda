#include "Cuts.h"

#include <algorithm>
#include <cmath>

namespace fovea {

std::vector<CutPlane> Cuts::planes() const {
    std::vector<CutPlane> out;
    if (crop)
        for (int a = 0; a < 3; ++a) {
            Vec3 up, down;
            up[a] = 1;
            down[a] = -1;
            out.push_back({crop->lo, up});
            out.push_back({crop->hi, down});
        }
    out.insert(out.end(), clipPlanes.begin(), clipPlanes.end());
    return out;
}

IndexCuts indexCuts(const Cuts& cuts, Vec3 origin, const Mat3& direction, Vec3 spacing) {
    // p = origin + D S i, so dot(n, p - o) >= 0 is dot(S D^T n, i) >= dot(n, o - origin).
    IndexCuts out;
    for (const CutPlane& plane : cuts.planes()) {
        if (out.count == Cuts::MaxPlanes)
            break;
        const Vec3 a = direction.transposed() * plane.normal;
        IndexHalfSpace& h = out.planes[size_t(out.count++)];
        for (int r = 0; r < 3; ++r)
            h.a[r] = a[r] * spacing[r];
        h.b = dot(plane.normal, plane.origin - origin);
    }
    return out;
}

std::array<Vec3, 8> boxCorners(Vec3 lo, Vec3 hi) {
    std::array<Vec3, 8> corners;
    for (int c = 0; c < 8; ++c)
        corners[size_t(c)] = {c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z};
    return corners;
}

std::array<std::pair<int, int>, 12> boxEdges() {
    std::array<std::pair<int, int>, 12> out;
    size_t n = 0;
    for (int c = 0; c < 8; ++c)
        for (int bit : {1, 2, 4})
            if (!(c & bit))
                out[n++] = {c, c | bit};
    return out;
}

std::vector<Vec3> planeSection(const CutPlane& plane, const CropBox& box) {
    const Vec3 n = normalized(plane.normal);
    const std::array<Vec3, 8> c = boxCorners(box.lo, box.hi);
    std::vector<Vec3> points;
    for (auto [i, j] : boxEdges()) {
        const double a = dot(n, c[size_t(i)] - plane.origin), b = dot(n, c[size_t(j)] - plane.origin);
        if ((a < 0) != (b < 0) && a != b)
            points.push_back(c[size_t(i)] + (a / (a - b)) * (c[size_t(j)] - c[size_t(i)]));
    }
    if (points.size() < 3)
        return {};
    Vec3 centre;
    for (Vec3 p : points)
        centre = centre + (1.0 / double(points.size())) * p;
    const Vec3 u = normalized(points[0] - centre), v = cross(n, u);
    auto angle = [&](Vec3 p) { return std::atan2(dot(p - centre, v), dot(p - centre, u)); };
    std::sort(points.begin(), points.end(), [&](Vec3 p, Vec3 q) { return angle(p) < angle(q); });
    return points;
}

} // namespace fovea
