#pragma once

#include <QWidget>

#include <deque>

class QPainter;

namespace fovea {

// The last frames' times as stacked bars, newest on the right: the context
// pass at the bottom, the ROI pass on top, and a line at the target frame
// time when one is set. A part a mode does not have is NaN and draws nothing.
class FrameTimePlot : public QWidget {
    Q_OBJECT
  public:
    static constexpr int Capacity = 120;

    explicit FrameTimePlot(QWidget* parent = nullptr);

    void addFrame(double contextMs, double roiMs);
    void clear();
    // Frames per second to mark with a line; 0 for none.
    void setTargetFps(double fps);
    double targetFps() const { return m_targetFps; }

    int frameCount() const { return int(m_frames.size()); }
    // The frame time at the top of the plot: covers every bar and the target line.
    double scaleMs() const;

    QSize sizeHint() const override { return {240, 90}; }
    QSize minimumSizeHint() const override { return {120, 48}; }

  protected:
    void paintEvent(QPaintEvent* event) override;

  private:
    struct Frame {
        double contextMs, roiMs; // NaN: the mode has no such part
    };
    void paintBars(QPainter& painter, const QRectF& area, double scale) const;
    void paintTarget(QPainter& painter, const QRectF& area, double scale) const;

    std::deque<Frame> m_frames;
    double m_targetFps = 0;
};

} // namespace fovea
