#pragma once

#include "Camera.h"

#include <array>
#include <string>

namespace fovea {

// Where the patient is in a view. World coordinates are DICOM LPS: +x the
// patient's left, +y posterior, +z superior.

// The patient direction a world vector points to, as a radiologist labels
// it: the letters of the axes carrying at least half of the largest
// component, strongest first ("L", "PS", "RAI"). Empty for a zero vector.
std::string patientDirection(Vec3 v);

// The letters at the view's edges: what lies toward each edge of the screen.
struct EdgeLetters {
    std::string left, right, top, bottom;
    friend bool operator==(const EdgeLetters&, const EdgeLetters&) = default;
};
EdgeLetters edgeLetters(const Camera& camera);

// The screen's right and up (unit world vectors) for a camera, as the ray
// caster builds its rays (right = direction x view-up).
struct ScreenAxes {
    Vec3 right, up;
};
ScreenAxes screenAxes(const Camera& camera);

// The six views every workstation has, named by where the viewer stands:
// anterior looks toward +y with the head (+z) up; posterior toward -y; left
// (the patient's left) toward -x and right toward +x, head up; superior
// looks down toward -z and inferior up toward +z, anterior (-y) up in both
// (inferior is the radiological axial view: the patient's right on the
// screen's left).
enum class StandardView { Anterior, Posterior, Left, Right, Superior, Inferior };
constexpr std::array<StandardView, 6> AllStandardViews{StandardView::Anterior, StandardView::Posterior,
                                                      StandardView::Left,     StandardView::Right,
                                                      StandardView::Superior, StandardView::Inferior};
const char* standardViewName(StandardView view); // "anterior", ...

// That view of the bounds (x0,x1,y0,y1,z0,z1), fitted as resetCamera does,
// keeping `camera`'s projection and view angle.
Camera standardView(StandardView view, const double bounds[6], double aspect, Camera camera = {});

} // namespace fovea
