#include "PerformanceDock.h"

#include "WidgetNames.h"

#include "FrameTimePlot.h"

#include <QFormLayout>
#include <QLabel>
#include <QTimer>

#include <algorithm>

#include <cmath>
#include <limits>
#include <numeric>

namespace fovea {
namespace {

const QString Absent = QStringLiteral("—");

QString formatOrAbsent(double value, const QString& suffix, int decimals = 1) {
    if (!std::isfinite(value))
        return Absent;
    return QString::number(value, 'f', decimals) + suffix;
}

double orZero(double ms) { return std::isfinite(ms) && ms > 0 ? ms : 0.0; }

} // namespace

PerformanceDock::PerformanceDock(QWidget* parent) : QDockWidget(tr("Performance"), parent) {
    named(this, "performanceDock");
    m_clock.start();
    auto* body = new QWidget(this);
    auto* form = new QFormLayout(body);
    m_fps = named(new QLabel(body), "fpsLabel");
    m_frameMs = named(new QLabel(body), "frameMsLabel");
    m_contextMs = named(new QLabel(body), "contextMsLabel");
    m_roiMs = named(new QLabel(body), "roiMsLabel");
    m_roiPercent = named(new QLabel(body), "roiPercentLabel");
    m_blend = named(new QLabel(body), "blendLabel");
    m_plot = new FrameTimePlot(body);
    m_fps->setToolTip(tr("Frames painted on the screen in the last second"));
    m_frameMs->setToolTip(tr("Mean time of the last %1 frames' passes (context + ROI)").arg(FrameTimeWindow));
    form->addRow(tr("Display rate"), m_fps);
    form->addRow(tr("Frame time"), m_frameMs);
    form->addRow(tr("Context pass"), m_contextMs);
    form->addRow(tr("ROI pass"), m_roiMs);
    form->addRow(tr("ROI area"), m_roiPercent);
    form->addRow(tr("Blend"), m_blend);
    form->addRow(m_plot);
    setWidget(body);
    auto* tick = new QTimer(this); // the rate falls to "idle" without new frames
    tick->setInterval(250);
    connect(tick, &QTimer::timeout, this, [this] { showRateAt(nowMs()); });
    tick->start();
    clear();
}

void PerformanceDock::addFrame(double contextMs, double roiMs, double roiFraction) {
    m_recentFrameMs.push_back(orZero(contextMs) + orZero(roiMs));
    while (m_recentFrameMs.size() > size_t(FrameTimeWindow))
        m_recentFrameMs.pop_front();
    m_contextMs->setText(formatOrAbsent(contextMs, tr(" ms")));
    m_roiMs->setText(formatOrAbsent(roiMs, tr(" ms")));
    m_roiPercent->setText(formatOrAbsent(roiFraction * 100.0, tr(" %")));
    m_frameMs->setText(formatOrAbsent(meanFrameMs(), tr(" ms")));
    m_plot->addFrame(contextMs, roiMs);
}

void PerformanceDock::framePainted() { framePainted(nowMs()); }

void PerformanceDock::framePainted(qint64 atMs) {
    m_paintedAt.push_back(atMs);
    showRateAt(atMs);
}

double PerformanceDock::displayRate(qint64 now) const {
    const auto shown = std::count_if(m_paintedAt.begin(), m_paintedAt.end(),
                                     [now](qint64 at) { return at > now - RateWindowMs && at <= now; });
    return double(shown) * 1000.0 / double(RateWindowMs);
}

void PerformanceDock::showRateAt(qint64 now) {
    while (!m_paintedAt.empty() && m_paintedAt.front() <= now - RateWindowMs)
        m_paintedAt.pop_front();
    const double rate = displayRate(now);
    m_fps->setText(rate > 0 ? QString::number(rate, 'f', 0) + tr(" fps") : tr("idle"));
}

void PerformanceDock::clear() {
    m_recentFrameMs.clear();
    m_paintedAt.clear();
    for (QLabel* label : {m_frameMs, m_contextMs, m_roiMs, m_roiPercent})
        label->setText(Absent);
    m_fps->setText(tr("idle"));
    m_plot->clear();
}

void PerformanceDock::setBlend(Blend view, std::optional<Blend> lens) {
    QString text = QString::fromLatin1(blendName(view));
    if (lens && *lens != view)
        text += tr(", lens %1").arg(QString::fromLatin1(blendName(*lens)));
    m_blend->setText(text);
}

void PerformanceDock::setTargetFps(double fps) { m_plot->setTargetFps(fps); }

// Frames that took no measurable time (or had no parts at all) give none.
double PerformanceDock::meanFrameMs() const {
    if (m_recentFrameMs.empty())
        return std::numeric_limits<double>::quiet_NaN();
    const double total = std::accumulate(m_recentFrameMs.begin(), m_recentFrameMs.end(), 0.0);
    if (total <= 0)
        return std::numeric_limits<double>::quiet_NaN();
    return total / double(m_recentFrameMs.size());
}

} // namespace fovea
