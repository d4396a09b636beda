#include "Camera.h"
#include "PatientOrientation.h"

#include <QTest>

#include <cmath>
#include <numbers>

using namespace fovea;

namespace {
bool near(Vec3 a, Vec3 b, double tol = 1e-9) { return norm(a - b) < tol; }
} // namespace

class TestCamera : public QObject {
    Q_OBJECT
  private slots:
    void resetCameraLikeVtk() {
        const double bounds[6] = {-1, 1, -1, 1, -1, 1};
        const Camera c = resetCamera(bounds, 720.0 / 380.0);
        const double radius = std::sqrt(12.0) / 2;
        const double distance = radius / std::sin(15.0 * std::numbers::pi / 180);
        QVERIFY(near(c.focalPoint, {0, 0, 0}));
        QVERIFY(near(c.position, {0, 0, distance}));
        QVERIFY(near(c.viewUp, {0, 1, 0}));
        QCOMPARE(c.parallelScale, radius);
        // A tall viewport narrows the horizontal angle instead.
        const Camera tall = resetCamera(bounds, 0.5);
        const double angle = 2 * std::atan(std::tan(15.0 * std::numbers::pi / 180) * 0.5);
        QVERIFY(near(tall.position, {0, 0, radius / std::sin(angle / 2)}));
        QCOMPARE(tall.parallelScale, radius / 0.5);
    }

    void raysFollowPixelConventions() {
        Camera c;
        c.position = {0, 0, 10};
        c.focalPoint = {0, 0, 0};
        const ViewRays rays(c, 200, 100);
        // The centre of the view looks at the focal point.
        const Ray centre = rays.through(100, 50);
        QVERIFY(near(centre.direction, {0, 0, -1}));
        // Row 0 is the view-up side, column 0 the left.
        QVERIFY(rays.through(100, 0).direction.y > 0);
        QVERIFY(rays.through(0, 50).direction.x < 0);
        // The top edge is half the vertical view angle above the axis.
        const Ray top = rays.through(100, 0);
        const double angle = std::acos(dot(top.direction, {0, 0, -1})) * 180 / std::numbers::pi;
        QVERIFY(std::abs(angle - 15.0) < 1e-9);

        c.parallel = true;
        c.parallelScale = 5;
        const ViewRays flat(c, 200, 100);
        const Ray corner = flat.through(0, 0);
        QVERIFY(near(corner.direction, {0, 0, -1}));
        QVERIFY(near(corner.origin, {-10, 5, 10}));
    }

    // project() inverts through(): a point on the ray through a view
    // position projects back to it, for both projections.
    void projectInvertsThrough() {
        for (bool parallel : {false, true}) {
            Camera c;
            c.position = {10, -200, 30};
            c.focalPoint = {5, 0, 20};
            c.viewUp = {0, 0, 1};
            c.parallel = parallel;
            c.parallelScale = 80;
            const ViewRays rays(c, 320, 200);
            for (auto [px, py] : {std::pair{0.5, 0.5}, {160.0, 100.0}, {301.25, 17.75}}) {
                const Ray r = rays.through(px, py);
                const auto back = rays.project(r.origin + 150.0 * r.direction);
                QVERIFY(back);
                QVERIFY(std::abs((*back)[0] - px) < 1e-9 && std::abs((*back)[1] - py) < 1e-9);
            }
            QCOMPARE(bool(rays.project(c.position - 10.0 * c.directionOfProjection())), parallel);
        }
    }

    void motionsKeepDistance() {
        Camera c;
        c.position = {0, 0, 10};
        azimuth(c, 90);
        QVERIFY(near(c.position, {10, 0, 0}, 1e-9));
        elevation(c, 45);
        QVERIFY(std::abs(norm(c.position) - 10) < 1e-9);
        QVERIFY(c.position.y > 0);
        orthogonalizeViewUp(c);
        QVERIFY(std::abs(dot(c.viewUp, c.directionOfProjection())) < 1e-12);
        dolly(c, 2);
        QVERIFY(std::abs(norm(c.position) - 5) < 1e-9);
    }

    // LPS letters, strongest axis first, every axis within half of it.
    void patientDirectionsNameTheStrongAxes() {
        QCOMPARE(patientDirection({1, 0, 0}), std::string("L"));
        QCOMPARE(patientDirection({-1, 0, 0}), std::string("R"));
        QCOMPARE(patientDirection({0, -2, 0}), std::string("A"));
        QCOMPARE(patientDirection({0, 0, 3}), std::string("S"));
        QCOMPARE(patientDirection({0.3, 0.9, 0}), std::string("P")); // 0.3 < half of 0.9
        QCOMPARE(patientDirection({0.6, 0.9, 0}), std::string("PL"));
        QCOMPARE(patientDirection({-1, -1, -1}), std::string("RAI"));
        QCOMPARE(patientDirection({0, 0, 0}), std::string());
    }

    // Each standard view looks along its LPS axis with its up, is fitted to
    // the bounds as resetCamera fits, and reads the letters a radiologist
    // expects at its edges.
    void standardViewsFollowLps() {
        const double bounds[6] = {-100, 100, -80, 120, 0, 400};
        struct Expected {
            StandardView view;
            Vec3 direction, up;
            EdgeLetters letters; // left, right, top, bottom
        };
        const Expected all[] = {
            {StandardView::Anterior, {0, 1, 0}, {0, 0, 1}, {"R", "L", "S", "I"}},
            {StandardView::Posterior, {0, -1, 0}, {0, 0, 1}, {"L", "R", "S", "I"}},
            {StandardView::Left, {-1, 0, 0}, {0, 0, 1}, {"A", "P", "S", "I"}},
            {StandardView::Right, {1, 0, 0}, {0, 0, 1}, {"P", "A", "S", "I"}},
            {StandardView::Superior, {0, 0, -1}, {0, -1, 0}, {"L", "R", "A", "P"}},
            {StandardView::Inferior, {0, 0, 1}, {0, -1, 0}, {"R", "L", "A", "P"}},
        };
        for (const Expected& e : all) {
            const Camera c = standardView(e.view, bounds, 1.5);
            const Vec3 d = c.directionOfProjection();
            QVERIFY2(norm(d - e.direction) < 1e-12, standardViewName(e.view));
            QVERIFY2(norm(normalized(c.viewUp) - e.up) < 1e-12, standardViewName(e.view));
            QVERIFY(norm(c.focalPoint - Vec3{0, 20, 200}) < 1e-9);
            const Camera fitted = resetCamera(bounds, 1.5, c);
            QVERIFY(norm(fitted.position - c.position) < 1e-9);
            QCOMPARE(edgeLetters(c), e.letters);
        }
    }
};

QTEST_GUILESS_MAIN(TestCamera)
#include "tst_camera.moc"
