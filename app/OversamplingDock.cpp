#include "OversamplingDock.h"

#include "WidgetNames.h"

#include <QComboBox>
#include <QFormLayout>
#include <QLabel>
#include <QSignalBlocker>
#include <QSpinBox>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace fovea {
namespace {

// DESIGN.md, optical model: R rays per pixel on a fixed sub-pixel pattern.
constexpr int RayCounts[] = {1, 4, 16, 64};
constexpr double NaN = std::numeric_limits<double>::quiet_NaN();

const QString Absent = QStringLiteral("—");

int nearestRayCount(int rays) {
    int best = RayCounts[0];
    for (int r : RayCounts)
        if (std::abs(r - rays) < std::abs(best - rays))
            best = r;
    return best;
}

double median(std::deque<double> values) {
    if (values.empty())
        return NaN;
    std::sort(values.begin(), values.end());
    const size_t n = values.size();
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// Whole milliseconds from 10 ms on; below, a tenth matters.
QString formatMs(double ms) { return QString::number(ms, 'f', ms < 10 ? 1 : 0); }

QString formatRatio(double ratio) { return QString::number(ratio, 'f', ratio < 100 ? 1 : 0); }

} // namespace

OversamplingDock::OversamplingDock(QWidget* parent) : QDockWidget(tr("Oversampling"), parent) {
    named(this, "oversamplingDock");
    auto* body = new QWidget(this);
    auto* form = new QFormLayout(body);
    m_raysPerPixel = named(new QComboBox(body), "raysPerPixelCombo");
    for (int rays : RayCounts)
        m_raysPerPixel->addItem(QString::number(rays), rays);
    m_raysPerPixel->setToolTip(tr("Rays averaged per pixel inside the ROI (fixed sub-pixel pattern)"));
    m_stepFactor = named(new QSpinBox(body), "stepFactorSpinBox");
    m_stepFactor->setRange(1, MaxStepFactor);
    m_stepFactor->setPrefix(tr("÷"));
    m_stepFactor->setToolTip(tr("Divides the ray step inside the ROI (with opacity correction)"));
    m_cost = named(new QLabel(Absent, body), "oversamplingCostLabel");
    m_cost->setToolTip(tr("The last ROI pass, and its cost per ROI area against frames at 1 ray per pixel "
                          "and step factor 1 (medians of the last %1 frames)")
                           .arg(CostWindow));
    form->addRow(tr("Rays per pixel"), m_raysPerPixel);
    form->addRow(tr("Step factor"), m_stepFactor);
    form->addRow(tr("Cost"), m_cost);
    setWidget(body);

    connect(m_raysPerPixel, &QComboBox::currentIndexChanged, this, &OversamplingDock::emitOversampling);
    connect(m_stepFactor, &QSpinBox::valueChanged, this, &OversamplingDock::emitOversampling);
}

int OversamplingDock::raysPerPixel() const { return m_raysPerPixel->currentData().toInt(); }

int OversamplingDock::stepFactor() const { return m_stepFactor->value(); }

void OversamplingDock::setOversampling(int raysPerPixel, int stepFactor) {
    const QSignalBlocker a(m_raysPerPixel), b(m_stepFactor);
    m_raysPerPixel->setCurrentIndex(m_raysPerPixel->findData(nearestRayCount(raysPerPixel)));
    m_stepFactor->setValue(std::clamp(stepFactor, 1, MaxStepFactor));
}

void OversamplingDock::addMeasurement(int raysPerPixel, int stepFactor, double roiMs, double roiFraction) {
    if (!std::isfinite(roiMs) || roiMs <= 0)
        return;
    if (!std::isfinite(roiFraction) || roiFraction <= 0) {
        setMeasuredCost(roiMs, NaN); // no area to compare per
        return;
    }
    std::deque<double>& costs = m_costs[{raysPerPixel, stepFactor}];
    costs.push_back(roiMs / roiFraction);
    while (costs.size() > CostWindow)
        costs.pop_front();
    const auto baseline = m_costs.find({1, 1});
    if (baseline == m_costs.end()) {
        setMeasuredCost(roiMs, NaN);
        return;
    }
    // The ratio of medians, shown as the ms the current ROI would take at one ray.
    const double ratio = median(costs) / median(baseline->second);
    setMeasuredCost(roiMs, roiMs / ratio);
}

void OversamplingDock::setMeasuredCost(double roiMsNow, double roiMsAtOneRay) {
    if (!std::isfinite(roiMsNow) || roiMsNow < 0) {
        m_cost->setText(Absent);
        return;
    }
    QString text = tr("ROI pass %1 ms").arg(formatMs(roiMsNow));
    if (std::isfinite(roiMsAtOneRay) && roiMsAtOneRay > 0)
        text += tr(" (×%1 vs 1 ray)").arg(formatRatio(roiMsNow / roiMsAtOneRay));
    m_cost->setText(text);
}

void OversamplingDock::clearMeasurements() {
    m_costs.clear();
    m_cost->setText(Absent);
}

void OversamplingDock::emitOversampling() { emit oversamplingChanged(raysPerPixel(), stepFactor()); }

} // namespace fovea
