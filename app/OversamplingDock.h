#pragma once

#include <QDockWidget>

#include <deque>
#include <map>
#include <utility>

class QComboBox;
class QLabel;
class QSpinBox;

namespace fovea {

// Localized oversampling (DESIGN.md, "Inspection tools"): rays per pixel
// and the step factor inside the ROI, and what they cost, as measured.
// Setters never emit; oversamplingChanged reports what the user changed.
class OversamplingDock : public QDockWidget {
    Q_OBJECT
  public:
    static constexpr int MaxStepFactor = 8;
    // Frames per setting whose median the cost ratio uses (one slow frame
    // does not swing it).
    static constexpr size_t CostWindow = 5;

    explicit OversamplingDock(QWidget* parent = nullptr);

    int raysPerPixel() const;
    int stepFactor() const;
    // Rays per pixel snap to the nearest of 1, 4, 16, 64; the step factor
    // is clamped to 1..MaxStepFactor.
    void setOversampling(int raysPerPixel, int stepFactor);

    // One rendered frame's ROI pass at the setting it used, and the ROI's
    // share of the view (0..1). The cost is compared per ROI area with the
    // frames at 1 ray per pixel and step factor 1, so a ROI that grew does
    // not read as oversampling cost. Non-finite or non-positive figures
    // are ignored.
    void addMeasurement(int raysPerPixel, int stepFactor, double roiMs, double roiFraction);
    // Shows the cost directly: "ROI pass 42 ms (×3.8 vs 1 ray)"; a
    // non-finite roiMsAtOneRay leaves the comparison out.
    void setMeasuredCost(double roiMsNow, double roiMsAtOneRay);
    // Forgets the measurements (a new volume, view size or mode).
    void clearMeasurements();

  signals:
    void oversamplingChanged(int raysPerPixel, int stepFactor);

  private:
    void emitOversampling();

    QComboBox* m_raysPerPixel;
    QSpinBox* m_stepFactor;
    QLabel* m_cost;
    // ROI ms per unit of ROI fraction, the last CostWindow frames per setting.
    std::map<std::pair<int, int>, std::deque<double>> m_costs;
};

} // namespace fovea
