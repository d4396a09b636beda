#include "PerformanceDock.h"

#include "WidgetNames.h"

#include "FrameTimePlot.h"

#include <QFormLayout>
#include <QLabel>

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
    auto* body = new QWidget(this);
    auto* form = new QFormLayout(body);
    m_fps = named(new QLabel(body), "fpsLabel");
    m_contextMs = named(new QLabel(body), "contextMsLabel");
    m_roiMs = named(new QLabel(body), "roiMsLabel");
    m_roiPercent = named(new QLabel(body), "roiPercentLabel");
    m_blend = named(new QLabel(body), "blendLabel");
    m_plot = new FrameTimePlot(body);
    m_fps->setToolTip(tr("1000 / mean frame time (context + ROI) of the last %1 frames").arg(FpsWindow));
    form->addRow(tr("Frame rate"), m_fps);
    form->addRow(tr("Context pass"), m_contextMs);
    form->addRow(tr("ROI pass"), m_roiMs);
    form->addRow(tr("ROI area"), m_roiPercent);
    form->addRow(tr("Blend"), m_blend);
    form->addRow(m_plot);
    setWidget(body);
    clear();
}

void PerformanceDock::addFrame(double contextMs, double roiMs, double roiFraction) {
    m_recentFrameMs.push_back(orZero(contextMs) + orZero(roiMs));
    while (m_recentFrameMs.size() > size_t(FpsWindow))
        m_recentFrameMs.pop_front();
    m_contextMs->setText(formatOrAbsent(contextMs, tr(" ms")));
    m_roiMs->setText(formatOrAbsent(roiMs, tr(" ms")));
    m_roiPercent->setText(formatOrAbsent(roiFraction * 100.0, tr(" %")));
    m_fps->setText(formatOrAbsent(fps(), tr(" fps")));
    m_plot->addFrame(contextMs, roiMs);
}

void PerformanceDock::clear() {
    m_recentFrameMs.clear();
    for (QLabel* label : {m_fps, m_contextMs, m_roiMs, m_roiPercent})
        label->setText(Absent);
    m_plot->clear();
}

void PerformanceDock::setBlend(Blend view, std::optional<Blend> lens) {
    QString text = QString::fromLatin1(blendName(view));
    if (lens && *lens != view)
        text += tr(", lens %1").arg(QString::fromLatin1(blendName(*lens)));
    m_blend->setText(text);
}

void PerformanceDock::setTargetFps(double fps) { m_plot->setTargetFps(fps); }

// Frames that took no measurable time (or had no parts at all) give no rate.
double PerformanceDock::fps() const {
    if (m_recentFrameMs.empty())
        return std::numeric_limits<double>::quiet_NaN();
    const double total = std::accumulate(m_recentFrameMs.begin(), m_recentFrameMs.end(), 0.0);
    if (total <= 0)
        return std::numeric_limits<double>::quiet_NaN();
    return 1000.0 * double(m_recentFrameMs.size()) / total;
}

} // namespace fovea
