#pragma once

#include <QPointF>
#include <QRect>
#include <QSize>

#include <vector>

namespace fovea {

// Resizes the ROI to hold a chosen frame rate. The control variable is the
// ROI's area as a fraction of the view, bounded by [minFraction,
// maxFraction]; the model behind it is frame time ≈ a + b·area.
//
// It is a sampled controller: after each change it lets one frame pass
// (caches refill), takes the median of the next few frame times (one slow
// frame moves nothing), and scales the area by (target / measured)^gain,
// at most maxStep per update. Each update uses frames rendered at the
// current size only, so there is no lag to overshoot on. Hysteresis stops
// the hunting: inside holdBand of the target it stops, and starts again
// only outside resumeBand.
class RoiGovernor {
  public:
    struct Settings {
        double targetFps = 30;
        double minFraction = 0.02;
        double maxFraction = 1.0;
        double initialFraction = 0.25;
        double gain = 0.8;       // of the log-error corrected per update
        double maxStep = 2.0;    // largest factor on the area per update
        double holdBand = 0.04;  // relative frame-time error that counts as on target
        double resumeBand = 0.08;
        int settleFrames = 1;    // frames ignored after a change
        int windowFrames = 3;    // frames whose median one update uses
    };

    RoiGovernor() : RoiGovernor(Settings{}) {}
    explicit RoiGovernor(Settings settings);

    // Feeds the time of a frame rendered at fraction(); returns the fraction
    // for the next frame. Non-positive or non-finite times are ignored.
    double addFrame(double frameMs);

    double fraction() const { return m_fraction; }
    bool holding() const { return m_holding; }
    const Settings& settings() const { return m_settings; }
    // Changes the target (the bounds, the gain…) and measures afresh.
    void setSettings(Settings settings);
    void setTargetFps(double fps);
    void reset(double fraction);

  private:
    void update(double medianMs);
    void restartWindow();

    Settings m_settings;
    double m_fraction;
    bool m_holding = false;
    int m_framesToSkip = 0;
    std::vector<double> m_window;
};

// The ROI for a view: `fraction` of the view's area with the view's aspect
// ratio, at least one pixel on each side.
QSize roiSize(QSize view, double fraction);
// A rectangle of `size` centred on a gaze point (view fractions, top-left
// origin), moved inside the view where it would stick out.
QRect roiAround(QSize view, QPointF gaze, QSize size);

} // namespace fovea
