#include "Cuts.h"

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

} // namespace fovea
