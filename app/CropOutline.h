#pragma once

#include "Cuts.h"
#include "SliceImage.h"

#include <QPointF>
#include <QRectF>

#include <functional>
#include <optional>

namespace fovea {

// A face of the crop box: the patient axis it is normal to, and which end.
struct CropFace {
    int axis = 0;
    bool high = false;
    friend bool operator==(CropFace, CropFace) = default;
};

// The crop box where a slice view's plane meets it: a rectangle whose four
// edges are four of the box's faces, each dragged to move its face. Only
// where the view's axes are patient axes (an acquisition tilted off them
// has no such rectangle).
class CropOutline {
  public:
    static std::optional<CropOutline> of(const VolumeGeometry& geometry, const SliceAxes& axes);

    // The rectangle in widget coordinates (toWidget maps a patient point),
    // none where the slice through `onSlice` lies outside the box.
    std::optional<QRectF> rect(const CropBox& box, Vec3 onSlice, const std::function<QPointF(Vec3)>& toWidget) const;
    // The face whose edge lies within `reach` pixels of `at`, the nearest.
    std::optional<CropFace> faceAt(const CropBox& box, Vec3 onSlice, const std::function<QPointF(Vec3)>& toWidget,
                                   QPointF at, double reach) const;
    // The box with `face` moved to the patient point's coordinate along its
    // axis, kept no smaller than zero (it does not pass the opposite face).
    static CropBox moved(CropBox box, CropFace face, Vec3 point);

  private:
    int m_right = 0, m_down = 1, m_normal = 2; // patient axes
};

} // namespace fovea
