#pragma once

#include "Scene.h"

#include <vector>

namespace fovea {

// A movie's scenes (DESIGN.md, "Export: movies"): an orbit, or an animation
// between keyframe scenes. Cameras must be resolved (sceneCamera) before.

// The camera `t` (0..1) of the way from `a` to `b` on the sphere about the
// focal point: the eye's direction from the focal point slerped, its
// distance, the focal point, the view angle and the parallel scale
// interpolated linearly, the view-up slerped and made orthogonal to the new
// direction. Exactly `a` at 0 and `b` at 1. Opposite directions turn about
// a's view-up.
Camera interpolateCamera(const Camera& a, const Camera& b, double t);

// The pointwise blend (1 - t) a + t b of two transfer functions, exact: both
// are piecewise linear, so the blend is too, with points at the union of
// their values. Two window/level ramps blend to the window between them.
TransferFunction blendTransferFunctions(const TransferFunction& a, const TransferFunction& b,
                                        double t);

// The scene `t` of the way from `a` to `b` (both with a camera): camera,
// TF, lens TF, ROI, background and opacity unit distance interpolated; the
// discrete settings (mode, blend, classification, shading, rays, cuts)
// are a's until t reaches 1.
Scene interpolateScene(const Scene& a, const Scene& b, double t);

// Why these scenes cannot be one animation (another volume, series or
// viewport, fewer than two, a missing camera), empty when they can.
QString keyframeMismatch(const std::vector<Scene>& keys);

// `frames` scenes from the first keyframe to the last, evenly spaced in
// keyframe time (each segment the same length), the last one the last key.
std::vector<Scene> keyframeScenes(const std::vector<Scene>& keys, int frames);

// One turn of `scene` (with a camera) about its view-up through the focal
// point in `frames` steps, the first the scene's own view.
std::vector<Scene> orbitScenes(const Scene& scene, int frames);

} // namespace fovea
