#pragma once

#include "Camera.h"
#include "Cuts.h"

#include <QPointF>
#include <optional>
#include <vector>

class QPainter;

namespace fovea {

// The crop box and the clip planes over the 3-D view, with handles the mouse
// drags (docs/DESIGN.md, "Cuts"): the box's edges and a handle at each face's
// centre, which moves that face along its axis; each plane's outline in the
// box, a handle at its origin, which moves it along its normal, and one at
// the tip of its normal, which turns it about its origin. Geometry only, in
// view pixels (ViewRays' positions); VolumeView paints it and routes the mouse.
class CutHandles {
  public:
    enum class Kind { CropFace, PlaneOrigin, PlaneTip };
    struct Grab {
        Kind kind = Kind::CropFace;
        int index = 0; // a face: axis * 2 + (high ? 1 : 0); a plane: its index in Cuts::clipPlanes
        friend bool operator==(Grab, Grab) = default;
    };
    // The length of a plane's normal on the screen, in view pixels.
    static constexpr double TipPixels = 60;

    // `within`: the box the planes' outlines are cut to (the crop box if
    // any, else the volume's).
    CutHandles(const Cuts& cuts, const CropBox& volumeBox, const ViewRays& rays);

    // The handle within `reach` view pixels of `pixel`, the nearest.
    std::optional<Grab> hit(QPointF pixel, double reach) const;
    // Where a handle is drawn (view pixels); none when behind the camera.
    std::optional<QPointF> handlePosition(Grab grab) const;
    // `widgetPerPixel`: widget coordinates per view pixel.
    void paint(QPainter& painter, double widgetPerPixel) const;

    // The cuts after a drag of `grab` from `from` to `to` (view pixels) that
    // began on `atPress`: a face or an origin follows the pointer's motion
    // along the screen direction of its axis or normal (across the screen's
    // height when that direction looks into the screen); a tip follows the
    // pointer in the plane through the tip facing the camera.
    static Cuts dragged(const Cuts& atPress, Grab grab, const ViewRays& rays, QPointF from,
                        QPointF to);

  private:
    struct Handle {
        Grab grab;
        std::optional<QPointF> at;
    };
    struct Segment {
        QPointF a, b;
    };
    std::vector<Handle> m_handles;
    std::vector<Segment> m_box;                 // the crop box's edges
    std::vector<std::vector<QPointF>> m_planes; // each plane's outline in the box
    std::vector<Segment> m_normals;             // origin to tip
};

} // namespace fovea
