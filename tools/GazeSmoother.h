#pragma once

#include "GazeSample.h"
#include "OneEuroFilter.h"

namespace fovea {

// Smooths raw gaze with a 1-euro filter on x and y (DESIGN.md, "Inspection
// tools"). An invalid sample holds the last point: it comes out as that
// point with valid = false, so a blink does not move the ROI.
class GazeSmoother {
  public:
    struct Settings {
        double minCutoffHz = 1.0;
        double beta = 0.007;
        double derivativeCutoffHz = 1.0;
    };

    GazeSmoother() : GazeSmoother(Settings{}) {}
    explicit GazeSmoother(Settings settings);

    // Filters one sample; positions are clamped to the screen (0..1).
    // Samples not measurably later than the previous one (bursts, a
    // non-finite t) keep the filter's state instead of dividing by a zero
    // time step. Whatever comes in, x and y come out finite and in 0..1,
    // and t finite and never decreasing.
    GazeSample push(const GazeSample& raw);
    void reset();

    const Settings& settings() const { return m_settings; }
    void setSettings(Settings settings);
    // The point an invalid sample repeats; the screen centre until the
    // first valid one.
    GazeSample held() const { return m_held; }

  private:
    Settings m_settings;
    OneEuroFilter m_x, m_y;
    GazeSample m_held;
    bool m_haveTime = false;
    double m_lastT = 0;
};

} // namespace fovea
