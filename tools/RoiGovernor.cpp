#include "RoiGovernor.h"

#include "Median.h"

#include <algorithm>
#include <cmath>

namespace fovea {
namespace {

// Settings that cannot make the controller divide by zero or run away.
RoiGovernor::Settings sanitized(RoiGovernor::Settings s) {
    s.targetFps = std::isfinite(s.targetFps) && s.targetFps > 0 ? s.targetFps : 30.0;
    s.minFraction = std::clamp(s.minFraction, 1e-6, 1.0);
    s.maxFraction = std::clamp(s.maxFraction, s.minFraction, 1.0);
    s.gain = std::clamp(s.gain, 0.05, 1.0);
    s.maxStep = std::max(s.maxStep, 1.01);
    s.holdBand = std::max(s.holdBand, 0.0);
    s.resumeBand = std::max(s.resumeBand, s.holdBand);
    s.settleFrames = std::max(s.settleFrames, 0);
    s.windowFrames = std::max(s.windowFrames, 1);
    return s;
}

} // namespace

RoiGovernor::RoiGovernor(Settings settings) : m_settings(sanitized(settings)) {
    reset(m_settings.initialFraction);
}

void RoiGovernor::setSettings(Settings settings) {
    m_settings = sanitized(settings);
    m_fraction = std::clamp(m_fraction, m_settings.minFraction, m_settings.maxFraction);
    m_holding = false;
    restartWindow();
}

void RoiGovernor::setTargetFps(double fps) {
    Settings s = m_settings;
    s.targetFps = fps;
    setSettings(s);
}

void RoiGovernor::reset(double fraction) {
    m_fraction = std::clamp(std::isfinite(fraction) ? fraction : m_settings.initialFraction,
                            m_settings.minFraction, m_settings.maxFraction);
    m_holding = false;
    restartWindow();
}

void RoiGovernor::restartWindow() {
    m_window.clear();
    m_framesToSkip = m_settings.settleFrames;
}

double RoiGovernor::addFrame(double frameMs) {
    if (!std::isfinite(frameMs) || frameMs <= 0)
        return m_fraction;
    if (m_framesToSkip > 0) {
        --m_framesToSkip;
        return m_fraction;
    }
    m_window.push_back(frameMs);
    if (m_window.size() >= size_t(m_settings.windowFrames)) {
        const double measured = median(m_window);
        m_window.clear();
        update(measured);
    }
    return m_fraction;
}

void RoiGovernor::update(double medianMs) {
    const double targetMs = 1000.0 / m_settings.targetFps;
    const double error = std::abs(medianMs / targetMs - 1.0);
    m_holding = m_holding ? error <= m_settings.resumeBand : error <= m_settings.holdBand;
    if (m_holding)
        return;
    const double maxLogStep = std::log(m_settings.maxStep);
    const double logStep =
        std::clamp(m_settings.gain * std::log(targetMs / medianMs), -maxLogStep, maxLogStep);
    const double next = std::clamp(m_fraction * std::exp(logStep), m_settings.minFraction,
                                   m_settings.maxFraction);
    if (next != m_fraction) {
        m_fraction = next;
        restartWindow();
    }
}

QSize roiSize(QSize view, double fraction) {
    const double side = std::sqrt(std::clamp(fraction, 0.0, 1.0));
    const int w = std::clamp(int(std::lround(view.width() * side)), 1, std::max(view.width(), 1));
    const int h = std::clamp(int(std::lround(view.height() * side)), 1, std::max(view.height(), 1));
    return {w, h};
}

QRect roiAround(QSize view, QPointF gaze, QSize size) {
    const int w = std::min(size.width(), view.width());
    const int h = std::min(size.height(), view.height());
    const double cx = std::clamp(gaze.x(), 0.0, 1.0) * view.width();
    const double cy = std::clamp(gaze.y(), 0.0, 1.0) * view.height();
    const int left = std::clamp(int(std::lround(cx - w / 2.0)), 0, view.width() - w);
    const int top = std::clamp(int(std::lround(cy - h / 2.0)), 0, view.height() - h);
    return {left, top, w, h};
}

} // namespace fovea
