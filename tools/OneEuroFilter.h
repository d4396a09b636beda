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

    // Filters a sample taken at time t (seconds). Never returns a
    // non-finite value, whatever comes in: a sample less than MinTimeStep
    // after the previous step (a burst, a clock step back, a non-finite t)
    // counts as no time passed and returns the held value; a non-finite
    // value is ignored (0 before the first finite one); a step whose
    // arithmetic overflows (huge values, odd parameters) restarts the
    // filter at the raw value.
    double filter(double value, double t);
    void reset() { m_initialised = false; }
    const Parameters& parameters() const { return m_p; }
    void setParameters(Parameters p) { m_p = p; }

    // Far below any tracker's sample interval (0.5 ms at 2 kHz), far above
    // the denormal steps at which the derivative (change / dt) overflows.
    static constexpr double MinTimeStep = 1e-6;

  private:
    static double alpha(double cutoffHz, double dt);
    double restartAt(double value, double t);

    Parameters m_p;
    bool m_initialised = false;
    double m_lastT = 0, m_value = 0, m_derivative = 0;
};

} // namespace fovea
