#include "GazeSmoother.h"

#include <algorithm>
#include <cmath>

namespace fovea {
namespace {

OneEuroFilter::Parameters filterParameters(const GazeSmoother::Settings& s) {
    return {s.minCutoffHz, s.beta, s.derivativeCutoffHz};
}

double clampToScreen(double v) { return std::clamp(v, 0.0, 1.0); }

// std::clamp passes NaN through; the held coordinate stands in for it.
double onScreen(double v, double held) { return std::isfinite(v) ? clampToScreen(v) : held; }

} // namespace

GazeSmoother::GazeSmoother(Settings settings)
    : m_settings(settings), m_x(filterParameters(settings)), m_y(filterParameters(settings)) {}

void GazeSmoother::setSettings(Settings settings) {
    m_settings = settings;
    m_x.setParameters(filterParameters(settings));
    m_y.setParameters(filterParameters(settings));
}

void GazeSmoother::reset() {
    m_x.reset();
    m_y.reset();
    m_held = GazeSample{};
    m_haveTime = false;
    m_lastT = 0;
}

GazeSample GazeSmoother::push(const GazeSample& raw) {
    // Time never runs backwards in the output, even if a source's does, and
    // is always finite (a non-finite t is "no time passed").
    const double rawT = std::isfinite(raw.t) ? raw.t : m_lastT;
    const double t = m_haveTime ? std::max(rawT, m_lastT) : rawT;
    m_haveTime = true;
    m_lastT = t;
    const bool usable = raw.valid && std::isfinite(raw.x) && std::isfinite(raw.y);
    if (!usable) {
        GazeSample out = m_held;
        out.t = t;
        out.valid = false;
        return out;
    }
    // The filters skip the derivative step themselves when t did not
    // (measurably) advance, and never return a non-finite value.
    m_held.x = onScreen(m_x.filter(clampToScreen(raw.x), t), m_held.x);
    m_held.y = onScreen(m_y.filter(clampToScreen(raw.y), t), m_held.y);
    m_held.t = t;
    m_held.valid = true;
    return m_held;
}

} // namespace fovea
