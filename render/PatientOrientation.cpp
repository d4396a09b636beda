#include "PatientOrientation.h"

#include <algorithm>
#include <cmath>

namespace fovea {

std::string patientDirection(Vec3 v) {
    struct Axis {
        double weight;
        char letter;
    };
    std::array<Axis, 3> axes{Axis{std::abs(v.x), v.x > 0 ? 'L' : 'R'}, Axis{std::abs(v.y), v.y > 0 ? 'P' : 'A'},
                             Axis{std::abs(v.z), v.z > 0 ? 'S' : 'I'}};
    std::stable_sort(axes.begin(), axes.end(), [](const Axis& a, const Axis& b) { return a.weight > b.weight; });
    std::string letters;
    if (!(axes[0].weight > 0))
        return letters;
    for (const Axis& a : axes)
        if (a.weight >= 0.5 * axes[0].weight)
            letters += a.letter;
    return letters;
}

ScreenAxes screenAxes(const Camera& camera) {
    const Vec3 forward = camera.directionOfProjection();
    const Vec3 right = normalized(cross(forward, camera.viewUp));
    return {right, cross(right, forward)};
}

EdgeLetters edgeLetters(const Camera& camera) {
    const ScreenAxes a = screenAxes(camera);
    return {patientDirection(-a.right), patientDirection(a.right), patientDirection(a.up),
            patientDirection(-a.up)};
}

const char* standardViewName(StandardView view) {
    switch (view) {
    case StandardView::Anterior:
        return "anterior";
    case StandardView::Posterior:
        return "posterior";
    case StandardView::Left:
        return "left";
    case StandardView::Right:
        return "right";
    case StandardView::Superior:
        return "superior";
    case StandardView::Inferior:
        return "inferior";
    }
    return "";
}

Camera standardView(StandardView view, const double bounds[6], double aspect, Camera camera) {
    Vec3 direction, up{0, 0, 1};
    switch (view) {
    case StandardView::Anterior:
        direction = {0, 1, 0};
        break;
    case StandardView::Posterior:
        direction = {0, -1, 0};
        break;
    case StandardView::Left:
        direction = {-1, 0, 0};
        break;
    case StandardView::Right:
        direction = {1, 0, 0};
        break;
    case StandardView::Superior:
        direction = {0, 0, -1};
        up = {0, -1, 0};
        break;
    case StandardView::Inferior:
        direction = {0, 0, 1};
        up = {0, -1, 0};
        break;
    }
    camera.focalPoint = {0, 0, 0};
    camera.position = -direction;
    camera.viewUp = up;
    return resetCamera(bounds, aspect, camera);
}

} // namespace fovea
