#include "FrameTimePlot.h"

#include <QPainter>

#include <algorithm>
#include <cmath>

namespace fovea {
namespace {

double orZero(double ms) { return std::isfinite(ms) && ms > 0 ? ms : 0.0; }

// 1, 2 or 5 times a power of ten, at least `ms`: a scale that does not jitter
// with every frame and reads well as a label.
double niceCeiling(double ms) {
    const double power = std::pow(10.0, std::floor(std::log10(ms)));
    for (const double step : {1.0, 2.0, 5.0, 10.0})
        if (step * power >= ms)
            return step * power;
    return 10.0 * power;
}

const QColor ContextColour(70, 130, 200);
const QColor RoiColour(235, 150, 50);
const QColor TargetColour(220, 60, 60);

} // namespace

FrameTimePlot::FrameTimePlot(QWidget* parent) : QWidget(parent) {
    setObjectName("frameTimePlot");
    setAccessibleName("frameTimePlot");
    setToolTip(tr("Frame times: context pass (blue) and ROI pass (orange); red line: target frame rate"));
}

void FrameTimePlot::addFrame(double contextMs, double roiMs) {
    m_frames.push_back({contextMs, roiMs});
    while (m_frames.size() > size_t(Capacity))
        m_frames.pop_front();
    update();
}

void FrameTimePlot::clear() {
    m_frames.clear();
    update();
}

void FrameTimePlot::setTargetFps(double fps) {
    m_targetFps = std::isfinite(fps) && fps > 0 ? fps : 0.0;
    update();
}

double FrameTimePlot::scaleMs() const {
    double top = m_targetFps > 0 ? 1000.0 / m_targetFps : 0.0;
    for (const Frame& f : m_frames)
        top = std::max(top, orZero(f.contextMs) + orZero(f.roiMs));
    return niceCeiling(std::max(top, 1.0));
}

void FrameTimePlot::paintEvent(QPaintEvent*) {
    QPainter painter(this);
    painter.fillRect(rect(), palette().base());
    const double scale = scaleMs();
    const QRectF area = QRectF(rect()).adjusted(1, 1, -1, -1);
    paintBars(painter, area, scale);
    paintTarget(painter, area, scale);
    painter.setPen(palette().color(QPalette::Text));
    painter.drawText(area.adjusted(3, 1, -3, -1), Qt::AlignTop | Qt::AlignLeft, tr("%1 ms").arg(scale));
    painter.setPen(palette().color(QPalette::Mid));
    painter.drawRect(rect().adjusted(0, 0, -1, -1));
}

void FrameTimePlot::paintBars(QPainter& painter, const QRectF& area, double scale) const {
    const double barWidth = area.width() / Capacity;
    const double pixelsPerMs = area.height() / scale;
    // The newest frame sits at the right edge, so the plot scrolls to the left.
    double x = area.right() - barWidth * double(m_frames.size());
    for (const Frame& f : m_frames) {
        const double context = orZero(f.contextMs) * pixelsPerMs;
        const double roi = orZero(f.roiMs) * pixelsPerMs;
        painter.fillRect(QRectF(x, area.bottom() - context, barWidth, context), ContextColour);
        painter.fillRect(QRectF(x, area.bottom() - context - roi, barWidth, roi), RoiColour);
        x += barWidth;
    }
}

void FrameTimePlot::paintTarget(QPainter& painter, const QRectF& area, double scale) const {
    if (m_targetFps <= 0)
        return;
    const double y = area.bottom() - 1000.0 / m_targetFps * area.height() / scale;
    painter.setPen(QPen(TargetColour, 1, Qt::DashLine));
    painter.drawLine(QPointF(area.left(), y), QPointF(area.right(), y));
}

} // namespace fovea
