#include "OneEuroFilter.h"

#include <cmath>
#include <numbers>

namespace fovea {

double OneEuroFilter::alpha(double cutoffHz, double dt) {
    const double tau = 1.0 / (2.0 * std::numbers::pi * cutoffHz);
    return 1.0 / (1.0 + tau / dt);
}

double OneEuroFilter::filter(double value, double t) {
    if (!m_initialised) {
        m_initialised = true;
        m_lastT = t;
        m_value = value;
        m_derivative = 0;
        return m_value;
    }
    const double dt = t - m_lastT;
    if (!(dt > 0)) {
        // No time has passed: keep the smoothed state, do not extrapolate.
        return m_value;
    }
    m_lastT = t;
    const double rawDerivative = (value - m_value) / dt;
    m_derivative += alpha(m_p.derivativeCutoffHz, dt) * (rawDerivative - m_derivative);
    const double cutoff = m_p.minCutoffHz + m_p.beta * std::abs(m_derivative);
    m_value += alpha(cutoff, dt) * (value - m_value);
    return m_value;
}

} // namespace fovea
