#include "GazeRoiDriver.h"

#include <QScreen>
#include <QWidget>

#include <cmath>

namespace fovea {

GazeRoiDriver::GazeRoiDriver(QWidget* view, QObject* parent) : QObject(parent), m_view(view) {}

QSize GazeRoiDriver::viewPixels() const {
    const qreal dpr = m_view->devicePixelRatioF();
    return {std::max(1, int(std::lround(m_view->width() * dpr))), std::max(1, int(std::lround(m_view->height() * dpr)))};
}

QPointF GazeRoiDriver::toViewFraction(QPointF f) const {
    const QScreen* screen = m_view->screen();
    if (!screen || m_view->width() < 1 || m_view->height() < 1)
        return f;
    const QRect g = screen->geometry();
    const QPointF global(g.x() + f.x() * g.width(), g.y() + f.y() * g.height());
    const QPointF local = m_view->mapFromGlobal(global);
    return {local.x() / m_view->width(), local.y() / m_view->height()};
}

QSize GazeRoiDriver::roiSizeNow() const {
    if (m_governorOn)
        return roiSize(viewPixels(), m_governor.fraction());
    if (m_roi)
        return {m_roi->width, m_roi->height};
    return roiSize(viewPixels(), 0.1);
}

void GazeRoiDriver::setGovernor(bool enabled, double targetFps) {
    m_governorOn = enabled;
    const QSize view = viewPixels();
    const double fraction =
        m_roi ? double(m_roi->width) * m_roi->height / (double(view.width()) * view.height()) : 0.1;
    m_governor.setTargetFps(targetFps);
    m_governor.reset(std::clamp(fraction, m_governor.settings().minFraction, m_governor.settings().maxFraction));
}

void GazeRoiDriver::onGaze(double x, double y, bool valid) {
    if (!valid)
        return; // the filter holds the point; nothing moves
    m_lastGaze = toViewFraction({x, y});
    const QRect r = roiAround(viewPixels(), m_lastGaze, roiSizeNow());
    const PixelRect next{r.x(), r.y(), r.width(), r.height()};
    if (!m_roi || *m_roi != next) {
        m_roi = next;
        emit roiRequested(next);
    }
}

void GazeRoiDriver::onFrame(const FrameTimes& times) {
    if (!m_governorOn || !std::isfinite(times.roiMs))
        return;
    const double ms = times.roiMs + (std::isfinite(times.contextMs) ? times.contextMs : 0.0);
    const double before = m_governor.fraction();
    const double after = m_governor.addFrame(ms);
    if (after == before || !m_roi)
        return;
    const QRect r = roiAround(viewPixels(), m_lastGaze, roiSize(viewPixels(), after));
    m_roi = PixelRect{r.x(), r.y(), r.width(), r.height()};
    emit roiRequested(*m_roi);
}

} // namespace fovea
