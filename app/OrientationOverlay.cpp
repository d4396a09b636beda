#include "OrientationOverlay.h"

#include <QFontMetricsF>
#include <QPainter>

#include <algorithm>

namespace fovea {
namespace {

constexpr double Margin = 6;
constexpr double MarkerRadius = 28;

} // namespace

void drawEdgeLetters(QPainter& painter, const QRectF& area, const EdgeLetters& letters) {
    QFont font = painter.font();
    font.setBold(true);
    font.setPointSizeF(std::max(9.0, font.pointSizeF() + 2));
    painter.setFont(font);
    const QRectF inner = area.adjusted(Margin, Margin, -Margin, -Margin);
    auto text = [&](Qt::Alignment align, const std::string& s) {
        const QString label = QString::fromStdString(s);
        painter.setPen(QColor(0, 0, 0, 200)); // a shadow keeps the letter legible on bone
        painter.drawText(inner.translated(1, 1), int(align), label);
        painter.setPen(QColor(255, 235, 120));
        painter.drawText(inner, int(align), label);
    };
    text(Qt::AlignLeft | Qt::AlignVCenter, letters.left);
    text(Qt::AlignRight | Qt::AlignVCenter, letters.right);
    text(Qt::AlignTop | Qt::AlignHCenter, letters.top);
    text(Qt::AlignBottom | Qt::AlignHCenter, letters.bottom);
}

namespace {

void drawMarker(QPainter& painter, const QRectF& area, const Camera& camera) {
    const ScreenAxes screen = screenAxes(camera);
    const Vec3 forward = camera.directionOfProjection();
    const QPointF centre(area.left() + Margin + MarkerRadius + 8, area.bottom() - Margin - MarkerRadius - 8);
    struct Axis {
        Vec3 world;
        const char* letter;
        QColor colour;
    };
    const Axis axes[] = {{{1, 0, 0}, "L", QColor(230, 80, 80)},
                         {{0, 1, 0}, "P", QColor(90, 200, 90)},
                         {{0, 0, 1}, "S", QColor(100, 150, 255)}};
    for (const Axis& a : axes) {
        const QPointF tip = centre + MarkerRadius * QPointF(dot(a.world, screen.right), -dot(a.world, screen.up));
        QColor c = a.colour;
        if (dot(a.world, forward) > 0.3) // pointing into the screen
            c.setAlpha(110);
        painter.setPen(QPen(c, 2.0));
        painter.drawLine(centre, tip);
        const QPointF label = centre + (MarkerRadius + 8) * QPointF(dot(a.world, screen.right), -dot(a.world, screen.up));
        painter.drawText(QRectF(label - QPointF(8, 8), QSizeF(16, 16)), Qt::AlignCenter, a.letter);
    }
}

} // namespace

void drawOrientation(QPainter& painter, const QRectF& area, const Camera& camera) {
    painter.save();
    painter.setRenderHint(QPainter::Antialiasing);
    drawEdgeLetters(painter, area, edgeLetters(camera));
    drawMarker(painter, area, camera);
    painter.restore();
}

} // namespace fovea
