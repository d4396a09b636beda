#include "MouseGazeSource.h"

#include <QCursor>
#include <QGuiApplication>
#include <QScreen>

#include <chrono>

namespace fovea {

MouseGazeSource::MouseGazeSource(QObject* parent) : GazeSource(parent) {
    using namespace std::chrono_literals;
    m_timer.setInterval(16ms); // ~60 Hz, a typical tracker's rate
    m_timer.setTimerType(Qt::PreciseTimer);
    connect(&m_timer, &QTimer::timeout, this, &MouseGazeSource::sample);
}

bool MouseGazeSource::openSource() {
    if (!qobject_cast<QGuiApplication*>(QCoreApplication::instance()))
        return fail(QStringLiteral("the mouse source needs a display (no GUI application)"));
    if (!QGuiApplication::primaryScreen())
        return fail(QStringLiteral("the mouse source needs a display (no screen)"));
    setState(State::Connected);
    m_timer.start();
    return true;
}

void MouseGazeSource::closeSource() { m_timer.stop(); }

void MouseGazeSource::sample() {
    GazeSample s;
    s.t = elapsedSeconds();
    const QScreen* screen = QGuiApplication::primaryScreen();
    if (screen && screen->geometry().width() > 0 && screen->geometry().height() > 0) {
        const QRect g = screen->geometry();
        const QPoint p = QCursor::pos();
        // Pixel centres, so the first and last pixel map inside 0..1.
        s.x = (p.x() - g.x() + 0.5) / g.width();
        s.y = (p.y() - g.y() + 0.5) / g.height();
        s.valid = g.contains(p);
    }
    emit sampleReady(s);
}

} // namespace fovea
