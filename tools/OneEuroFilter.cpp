#include "OneEuroFilter.h"

#include <cmath>
#include <numbers>

namespace fovea {

double OneEuroFilter::alpha(double cutoffHz, double dt) {
    const double tau = 1.0 / (2.0 * std::numbers::pi * cutoffHz);
    return 1.0 / (1.0 + tau / dt);
}

double OneEuroFilter::restartAt(double value, double t) {
    m_initialised = true;
    m_lastT = t;
    m_value = value;
    m_derivative = 0;
    return m_value;
}

double OneEuroFilter::filter(double value, double t) {
    if (!std::isfinite(value))
        return m_initialised ? m_value : 0.0;
    if (!std::isfinite(t)) // no step to take; a time to start from comes later
        return m_initialised ? m_value : value;
    if (!m_initialised)
        return restartAt(value, t);
    const double dt = t - m_lastT;
    if (!(dt >= MinTimeStep)) {
        // No time has passed: keep the smoothed state, do not extrapolate.
        // m_lastT stays, so that many tiny steps still add up to one.
        return m_value;
    }
    m_lastT = t;
    const double rawDerivative = (value - m_value) / dt;
    m_derivative += alpha(m_p.derivativeCutoffHz, dt) * (rawDerivative - m_derivative);
    const double cutoff = m_p.minCutoffHz + m_p.beta * std::abs(m_derivative);
    m_value += alpha(cutoff, dt) * (value - m_value);
    // One inf or NaN here would stay in the state for good (inf - inf).
    if (!std::isfinite(m_value) || !std::isfinite(m_derivative))
        return restartAt(value, t);
    return m_value;
}

} // namespace fovea
