#pragma once

#include "Blend.h"

#include <QDockWidget>

#include <optional>

#include <deque>

class QLabel;

namespace fovea {

class FrameTimePlot;

// Live frame times: the last frame's context and ROI passes, the ROI's share
// of the view, the frame rate and a plot of the last frames.
//
// The frame rate is 1000 / (mean frame time over the last FpsWindow frames),
// a frame's time being its context ms plus its ROI ms: the rate the renderer
// sustains while it has work, which is what the ROI governor holds. It is not
// the rate frames reach the screen, which drops to zero whenever nothing
// changes and would read as "slow" in a still view.
class PerformanceDock : public QDockWidget {
    Q_OBJECT
  public:
    static constexpr int FpsWindow = 10;

    explicit PerformanceDock(QWidget* parent = nullptr);

    // One rendered frame. A pass the mode does not have is NaN (shown as "—");
    // roiFraction is the ROI's share of the view's pixels, 0..1 (NaN: none).
    void addFrame(double contextMs, double roiMs, double roiFraction);
    void clear();
    // The projection the frames are made with, the lens' where it has its own.
    void setBlend(Blend view, std::optional<Blend> lens);
    // Marks the target frame rate in the plot; 0 for none.
    void setTargetFps(double fps);

    // NaN until a frame has been added.
    double fps() const;
    FrameTimePlot* plot() const { return m_plot; }

  private:
    QLabel* m_fps;
    QLabel* m_contextMs;
    QLabel* m_roiMs;
    QLabel* m_roiPercent;
    QLabel* m_blend;
    FrameTimePlot* m_plot;
    std::deque<double> m_recentFrameMs;
};

} // namespace fovea
