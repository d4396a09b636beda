#pragma once

#include "SliceView.h"

#include <QWidget>
#include <array>
#include <memory>

class QGridLayout;

namespace fovea {

class VolumeView;

// The window's centre: the 3-D view alone, or the "3D + slices" layout (the
// 3-D view top left, axial top right, coronal bottom left, sagittal bottom
// right) with one crosshair point shared by the three slice views.
class ViewArea : public QWidget {
    Q_OBJECT
  public:
    ViewArea(VolumeView* view, QWidget* parent = nullptr);

    void setSliceLayout(bool on);
    bool sliceLayout() const { return m_sliceLayout; }
    SliceView* sliceView(SliceOrientation orientation) const {
        return m_slices[size_t(orientation)];
    }

    // A new volume: the crosshair starts at its centre.
    void setVolume(std::shared_ptr<const Volume> volume);
    void setWindow(WindowLevel window);
    void setInterpolation(SliceInterpolation interpolation);
    void setCrosshair(Vec3 point);
    // The slice views' annotations on or off, and the acquisition's slice thickness.
    void setAnnotations(bool shown, double sliceThicknessMm);
    // The crop box's outline in the slice views.
    void setCropBox(std::optional<CropBox> box);
    Vec3 crosshair() const { return m_crosshair; }
    // The slice planes' turn off the acquisition axes (all three together).
    void setTilt(const Mat3& tilt);
    void resetTilt() { setTilt({}); }
    const Mat3& tilt() const { return m_tilt; }

  signals:
    void crosshairChanged(fovea::Vec3 point);
    // A slice view's Clip menu.
    void clipHereRequested(const fovea::CutPlane& plane);
    // A slice view's crop outline dragged.
    void cropBoxDragged(const fovea::CropBox& box);

  private:
    QGridLayout* m_grid;
    std::array<SliceView*, 3> m_slices{};
    Vec3 m_crosshair;
    Mat3 m_tilt;
    bool m_sliceLayout = false;
};

} // namespace fovea
