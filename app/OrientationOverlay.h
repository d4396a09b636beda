#pragma once

#include "PatientOrientation.h"

#include <QRectF>

class QPainter;

namespace fovea {

// The patient's orientation over the 3-D view, as a radiologist expects it:
// the letters of the patient directions at the view's four edges, and a
// marker in the lower left corner (the L, P and S axes as the camera sees
// them; an axis pointing away from the viewer is drawn dimmer).
// The letters alone, as drawOrientation and the slice views draw them.
void drawEdgeLetters(QPainter& painter, const QRectF& area, const EdgeLetters& letters);
void drawOrientation(QPainter& painter, const QRectF& area, const Camera& camera);

} // namespace fovea
