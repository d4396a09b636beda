#pragma once

#include "CpuRayCaster.h"
#include "RenderController.h"
#include "RoiGovernor.h"

#include <QObject>
#include <QPointF>

#include <optional>

class QWidget;

namespace fovea {

// The gaze-directed ROI: smoothed gaze points (screen fractions) place the
// ROI under the gaze in the view, and, when the governor is on, each frame's
// time resizes it to hold the target frame rate (the paper's auto-shrink).
class GazeRoiDriver : public QObject {
    Q_OBJECT
  public:
    // `view` maps screen fractions to its pixels (device pixels).
    explicit GazeRoiDriver(QWidget* view, QObject* parent = nullptr);

    void setGovernor(bool enabled, double targetFps);
    bool governorEnabled() const { return m_governorOn; }
    // The ROI now shown (its size is kept while the gaze moves it).
    void setRoi(std::optional<PixelRect> roi) { m_roi = roi; }
    void onGaze(double x, double y, bool valid);
    void onFrame(const FrameTimes& times);
    // Where a screen-fraction point falls in the view, in view fractions.
    QPointF toViewFraction(QPointF screenFraction) const;

  signals:
    void roiRequested(fovea::PixelRect roi);

  private:
    QSize viewPixels() const;
    QSize roiSizeNow() const;

    QWidget* m_view;
    std::optional<PixelRect> m_roi;
    RoiGovernor m_governor;
    bool m_governorOn = false;
    QPointF m_lastGaze{0.5, 0.5};
};

} // namespace fovea
