#include "CropOutline.h"

#include <algorithm>
#include <cmath>

namespace fovea {
namespace {

// The patient axis an index axis runs along, or -1 when it runs along none.
int patientAxisOf(const VolumeGeometry& geometry, int indexAxis) {
    const Vec3 d = geometry.direction.column(indexAxis);
    for (int p = 0; p < 3; ++p)
        if (std::abs(d[p]) > 1 - 1e-6)
            return p;
    return -1;
}

} // namespace

std::optional<CropOutline> CropOutline::of(const VolumeGeometry& geometry, const SliceAxes& axes) {
    CropOutline o;
    o.m_right = patientAxisOf(geometry, axes.right);
    o.m_down = patientAxisOf(geometry, axes.down);
    o.m_normal = patientAxisOf(geometry, axes.normal);
    if (o.m_right < 0 || o.m_down < 0 || o.m_normal < 0)
        return std::nullopt;
    return o;
}

std::optional<QRectF> CropOutline::rect(const CropBox& box, Vec3 onSlice,
                                        const std::function<QPointF(Vec3)>& toWidget) const {
    if (onSlice[m_normal] < box.lo[m_normal] || onSlice[m_normal] > box.hi[m_normal])
        return std::nullopt;
    Vec3 a = onSlice, b = onSlice;
    a[m_right] = box.lo[m_right];
    a[m_down] = box.lo[m_down];
    b[m_right] = box.hi[m_right];
    b[m_down] = box.hi[m_down];
    return QRectF(toWidget(a), toWidget(b)).normalized();
}

std::optional<CropFace> CropOutline::faceAt(const CropBox& box, Vec3 onSlice,
                                            const std::function<QPointF(Vec3)>& toWidget, QPointF at,
                                            double reach) const {
    const auto r = rect(box, onSlice, toWidget);
    if (!r)
        return std::nullopt;
    std::optional<CropFace> best;
    double nearest = reach;
    // Each face's edge: where it lies on the screen, and the span it covers.
    for (int axis : {m_right, m_down})
        for (bool high : {false, true}) {
            Vec3 p = onSlice;
            p[axis] = high ? box.hi[axis] : box.lo[axis];
            const QPointF w = toWidget(p);
            const bool vertical = axis == m_right;
            const double off = vertical ? std::abs(at.x() - w.x()) : std::abs(at.y() - w.y());
            const bool along = vertical ? at.y() >= r->top() - reach && at.y() <= r->bottom() + reach
                                        : at.x() >= r->left() - reach && at.x() <= r->right() + reach;
            if (along && off <= nearest) {
                nearest = off;
                best = CropFace{axis, high};
            }
        }
    return best;
}

CropBox CropOutline::moved(CropBox box, CropFace face, Vec3 point) {
    const double v = point[face.axis];
    if (!std::isfinite(v))
        return box;
    if (face.high)
        box.hi[face.axis] = std::max(v, box.lo[face.axis]);
    else
        box.lo[face.axis] = std::min(v, box.hi[face.axis]);
    return box;
}

} // namespace fovea
