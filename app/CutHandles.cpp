#include "CutHandles.h"

#include <QColor>
#include <QLineF>
#include <QPainter>
#include <QPolygonF>
#include <algorithm>
#include <cmath>

namespace fovea {
namespace {

const QColor CropColour(250, 230, 70);
const QColor PlaneColour(90, 200, 255);
constexpr double HandleRadius = 4;

std::optional<QPointF> projected(const ViewRays& rays, Vec3 p) {
    const auto at = rays.project(p);
    if (!at)
        return std::nullopt;
    return QPointF((*at)[0], (*at)[1]);
}

Vec3 axisVector(int axis) {
    Vec3 v;
    v[axis] = 1;
    return v;
}

Vec3 faceCentre(const CropBox& box, int face) {
    const int axis = face / 2;
    Vec3 c = 0.5 * (box.lo + box.hi);
    c[axis] = face % 2 ? box.hi[axis] : box.lo[axis];
    return c;
}

// How far one view pixel of drag moves a point along `direction` (mm):
// the drag's part along the direction's screen image, or, where that image
// is too short (the direction looks into the screen), the drag up the screen
// at the point's scale.
double millimetresAlong(const ViewRays& rays, Vec3 point, Vec3 direction, QPointF drag) {
    const auto a = projected(rays, point), b = projected(rays, point + direction);
    if (!a || !b)
        return 0;
    const QPointF s = *b - *a;
    const double s2 = QPointF::dotProduct(s, s);
    if (s2 > 0.25)
        return QPointF::dotProduct(drag, s) / s2;
    const Vec3 right = normalized(cross(rays.forward(), rays.camera().viewUp));
    const auto c = projected(rays, point + right);
    const double perMm = c ? QLineF(*a, *c).length() : 0;
    return perMm > 0 ? -drag.y() / perMm : 0;
}

// The plane's tip: TipPixels along its normal at the origin's screen scale.
Vec3 tipOf(const ViewRays& rays, const CutPlane& plane) {
    const Vec3 right = normalized(cross(rays.forward(), rays.camera().viewUp));
    const auto a = projected(rays, plane.origin), c = projected(rays, plane.origin + right);
    const double perMm = a && c ? QLineF(*a, *c).length() : 0;
    return plane.origin +
           (perMm > 0 ? CutHandles::TipPixels / perMm : 0.0) * normalized(plane.normal);
}

} // namespace

CutHandles::CutHandles(const Cuts& cuts, const CropBox& volumeBox, const ViewRays& rays) {
    const CropBox within = cuts.crop.value_or(volumeBox);
    if (cuts.crop) {
        const std::array<Vec3, 8> c = boxCorners(cuts.crop->lo, cuts.crop->hi);
        for (auto [i, j] : boxEdges()) {
            const auto a = projected(rays, c[size_t(i)]), b = projected(rays, c[size_t(j)]);
            if (a && b)
                m_box.push_back({*a, *b});
        }
        for (int face = 0; face < 6; ++face)
            m_handles.push_back(
                {{Kind::CropFace, face}, projected(rays, faceCentre(*cuts.crop, face))});
    }
    for (size_t p = 0; p < cuts.clipPlanes.size(); ++p) {
        const CutPlane& plane = cuts.clipPlanes[p];
        std::vector<QPointF> outline;
        for (Vec3 corner : planeSection(plane, within))
            if (const auto at = projected(rays, corner))
                outline.push_back(*at);
        m_planes.push_back(outline);
        const auto origin = projected(rays, plane.origin),
                   tip = projected(rays, tipOf(rays, plane));
        if (origin && tip)
            m_normals.push_back({*origin, *tip});
        m_handles.push_back({{Kind::PlaneOrigin, int(p)}, origin});
        m_handles.push_back({{Kind::PlaneTip, int(p)}, tip});
    }
}

std::optional<CutHandles::Grab> CutHandles::hit(QPointF pixel, double reach) const {
    // On a tie the first wins: a plane facing the camera has its tip on its
    // origin, and a press there moves it rather than turning it edge-on.
    std::optional<Grab> best;
    double nearest = reach;
    for (const Handle& h : m_handles) {
        const double d = h.at ? QLineF(*h.at, pixel).length() : reach + 1;
        if (d <= reach && (!best || d < nearest)) {
            nearest = d;
            best = h.grab;
        }
    }
    return best;
}

std::optional<QPointF> CutHandles::handlePosition(Grab grab) const {
    for (const Handle& h : m_handles)
        if (h.grab == grab)
            return h.at;
    return std::nullopt;
}

void CutHandles::paint(QPainter& painter, double s) const {
    painter.setBrush(Qt::NoBrush);
    painter.setPen(QPen(CropColour, 1.0));
    for (const Segment& e : m_box)
        painter.drawLine(e.a * s, e.b * s);
    painter.setPen(QPen(PlaneColour, 1.0, Qt::DashLine));
    for (const auto& outline : m_planes) {
        QPolygonF polygon;
        for (QPointF p : outline)
            polygon << p * s;
        painter.drawPolygon(polygon);
    }
    painter.setPen(QPen(PlaneColour, 1.5));
    for (const Segment& n : m_normals)
        painter.drawLine(n.a * s, n.b * s);
    for (const Handle& h : m_handles) {
        if (!h.at)
            continue;
        const QColor colour = h.grab.kind == Kind::CropFace ? CropColour : PlaneColour;
        painter.setPen(QPen(Qt::black, 1.0));
        painter.setBrush(h.grab.kind == Kind::PlaneTip ? QColor(Qt::white) : colour);
        painter.drawEllipse(*h.at * s, HandleRadius, HandleRadius);
    }
    painter.setBrush(Qt::NoBrush);
}

Cuts CutHandles::dragged(const Cuts& atPress, Grab grab, const ViewRays& rays, QPointF from,
                         QPointF to) {
    Cuts cuts = atPress;
    const QPointF drag = to - from;
    if (grab.kind == Kind::CropFace && cuts.crop) {
        const int axis = grab.index / 2;
        const bool high = grab.index % 2;
        const double mm =
            millimetresAlong(rays, faceCentre(*atPress.crop, grab.index), axisVector(axis), drag);
        CropBox& box = *cuts.crop;
        if (high)
            box.hi[axis] = std::max(box.hi[axis] + mm, box.lo[axis]);
        else
            box.lo[axis] = std::min(box.lo[axis] + mm, box.hi[axis]);
        return cuts;
    }
    if (grab.index < 0 || size_t(grab.index) >= cuts.clipPlanes.size())
        return cuts;
    CutPlane& plane = cuts.clipPlanes[size_t(grab.index)];
    const Vec3 n = normalized(plane.normal);
    if (grab.kind == Kind::PlaneOrigin) {
        plane.origin = plane.origin + millimetresAlong(rays, plane.origin, n, drag) * n;
        return cuts;
    }
    // The tip follows the pointer in the plane through it that faces the camera.
    const Vec3 tip = tipOf(rays, atPress.clipPlanes[size_t(grab.index)]);
    const Ray ray = rays.through(to.x(), to.y());
    const Vec3 f = rays.forward();
    const double across = dot(ray.direction, f);
    if (std::abs(across) < 1e-9)
        return cuts;
    const Vec3 on = ray.origin + (dot(tip - ray.origin, f) / across) * ray.direction;
    const Vec3 turned = on - plane.origin;
    if (norm(turned) > 1e-6 && std::isfinite(norm(turned)))
        plane.normal = normalized(turned);
    return cuts;
}

} // namespace fovea
