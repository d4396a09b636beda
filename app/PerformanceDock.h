#pragma once

#include "Blend.h"

#include <QDockWidget>
#include <QElapsedTimer>

#include <optional>

#include <deque>

class QLabel;

namespace fovea {

class FrameTimePlot;

// Live frame times: the last frame's context and ROI passes, the ROI's share
// of the view, the mean frame time, the display rate and a plot of the last
// frames.
//
// The display rate (fpsLabel) is the frames painted on the screen in the
// last second, counted as they are shown, "idle" when none was: the rate the
// user sees, which falls to nothing in a still view. The renderer's own work
// is the frame time (frameMsLabel: the mean context + ROI ms of the last
// FrameTimeWindow frames), in ms: a pass's inverse is never shown as a rate.
class PerformanceDock : public QDockWidget {
    Q_OBJECT
  public:
    static constexpr int FrameTimeWindow = 10;
    static constexpr qint64 RateWindowMs = 1000;

    explicit PerformanceDock(QWidget* parent = nullptr);

    // One rendered frame. A pass the mode does not have is NaN (shown as "—");
    // roiFraction is the ROI's share of the view's pixels, 0..1 (NaN: none).
    void addFrame(double contextMs, double roiMs, double roiFraction);
    // A frame reached the screen (now, or at `atMs` on the dock's clock).
    void framePainted();
    void framePainted(qint64 atMs);
    void clear();
    // The projection the frames are made with, the lens' where it has its own.
    void setBlend(Blend view, std::optional<Blend> lens);
    // Marks the target frame rate in the plot; 0 for none.
    void setTargetFps(double fps);

    // Frames painted in the RateWindowMs up to `nowMs` (the dock's clock:
    // ms since it was made), per second; the label shows it four times a second.
    double displayRate(qint64 nowMs) const;
    void showRateAt(qint64 nowMs);
    qint64 nowMs() const { return m_clock.elapsed(); }
    // The mean frame time (ms) of the last frames; NaN before any.
    double meanFrameMs() const;
    FrameTimePlot* plot() const { return m_plot; }

  private:
    QLabel* m_fps;
    QLabel* m_frameMs;
    QLabel* m_contextMs;
    QLabel* m_roiMs;
    QLabel* m_roiPercent;
    QLabel* m_blend;
    FrameTimePlot* m_plot;
    std::deque<double> m_recentFrameMs;
    std::deque<qint64> m_paintedAt;
    QElapsedTimer m_clock;
};

} // namespace fovea
