#pragma once

namespace fovea {

// The 1-euro filter (Casiez, Roussel, Vogel, CHI 2012) for one coordinate:
// a low-pass filter whose cutoff rises with speed, so gaze jitter at rest is
// smoothed while fast saccades keep little lag.
class OneEuroFilter {
  public:
    struct Parameters {
        double minCutoffHz = 1.0;
        double beta = 0.007;
        double derivativeCutoffHz = 1.0;
    };

    OneEuroFilter() = default;
    explicit OneEuroFilter(Parameters p) : m_p(p) {}

    // Filters a sample taken at time t (seconds). Samples with t not later
    // than the previous one (bursts, clock steps) update the value without
    // a derivative step instead of dividing by zero.
    double filter(double value, double t);
    void reset() { m_initialised = false; }
    const Parameters& parameters() const { return m_p; }
    void setParameters(Parameters p) { m_p = p; }

  private:
    static double alpha(double cutoffHz, double dt);

    Parameters m_p;
    bool m_initialised = false;
    double m_lastT = 0, m_value = 0, m_derivative = 0;
};

} // namespace fovea
