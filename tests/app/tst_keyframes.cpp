// A movie's scenes (frame/Keyframes.h): the camera on the sphere, the TFs
// blended pointwise, the frames spread evenly and ending on the keys.
#include "Keyframes.h"

#include <QTest>
#include <cmath>

using namespace fovea;

namespace {

Camera cameraAt(Vec3 position, Vec3 up = {0, 0, 1}) {
    Camera c;
    c.position = position;
    c.focalPoint = {0, 0, 0};
    c.viewUp = up;
    return c;
}

double angleBetween(Vec3 a, Vec3 b) {
    return std::acos(std::clamp(dot(normalized(a), normalized(b)), -1.0, 1.0)) * 180.0 / M_PI;
}

Scene sceneWith(const Camera& camera) {
    Scene s;
    s.volume = QStringLiteral("phantom:tiny");
    s.camera = camera;
    return s;
}

} // namespace

class TestKeyframes : public QObject {
    Q_OBJECT
  private slots:
    // The middle of a quarter turn from 100 mm to 300 mm away is 45° round
    // at 200 mm, with the view-up still orthogonal to the view; the ends
    // are the keys exactly.
    void theCameraIsSlerped() {
        const Camera a = cameraAt({100, 0, 0}), b = cameraAt({0, 300, 0});
        QCOMPARE(interpolateCamera(a, b, 0), a);
        QCOMPARE(interpolateCamera(a, b, 1), b);
        const Camera mid = interpolateCamera(a, b, 0.5);
        QVERIFY(std::abs(norm(mid.position) - 200) < 1e-9);
        QVERIFY(std::abs(angleBetween(mid.position, {1, 0, 0}) - 45) < 1e-9);
        QVERIFY(std::abs(angleBetween(mid.position, {0, 1, 0}) - 45) < 1e-9);
        QVERIFY(std::abs(dot(mid.viewUp, mid.directionOfProjection())) < 1e-12);
        const Camera quarter = interpolateCamera(a, b, 0.25);
        QVERIFY(std::abs(angleBetween(quarter.position, {1, 0, 0}) - 22.5) < 1e-9);
    }

    // Opposite views turn about the first view-up (a shortest turn), the
    // focal point and view angle move linearly, and the view-up is slerped.
    void oppositeViewsAndRolledViewUps() {
        const Camera a = cameraAt({100, 0, 0}), b = cameraAt({-100, 0, 0});
        const Camera mid = interpolateCamera(a, b, 0.5);
        QVERIFY(std::abs(mid.position.z) < 1e-9); // about z, a's view-up
        QVERIFY(std::abs(norm(mid.position) - 100) < 1e-9);
        Camera c = cameraAt({0, 0, 100}, {0, 1, 0}), d = cameraAt({0, 0, 100}, {1, 0, 0});
        d.focalPoint = {10, 0, 0};
        d.position = {10, 0, 100};
        d.viewAngle = 50;
        const Camera rolled = interpolateCamera(c, d, 0.5);
        QVERIFY(std::abs(rolled.focalPoint.x - 5) < 1e-12);
        QVERIFY(std::abs(rolled.viewAngle - 40) < 1e-12);
        QVERIFY(std::abs(angleBetween(rolled.viewUp, {1, 1, 0}) - 0) < 1e-6);
    }

    // The blend is the pointwise mix of the two TFs at every value (both
    // piecewise linear: exact at the union of their points), and two
    // windows blend to the window between them.
    void transferFunctionsBlendPointwise() {
        const TransferFunction a({{0, 0}, {100, 1}}, {{0, {1, 0, 0}}, {200, {1, 1, 1}}});
        const TransferFunction b({{50, 0.2}, {150, 0.6}, {300, 0}}, {{100, {0, 0, 1}}});
        for (double t : {0.25, 0.5, 0.8}) {
            const TransferFunction mix = blendTransferFunctions(a, b, t);
            for (double v = -20; v <= 320; v += 3.7) {
                const double want = (1 - t) * a.opacityAt(v) + t * b.opacityAt(v);
                QVERIFY2(std::abs(mix.opacityAt(v) - want) < 1e-12, qPrintable(QString::number(v)));
                const Rgb ca = a.colorAt(v), cb = b.colorAt(v), cm = mix.colorAt(v);
                QVERIFY(std::abs(cm.g - ((1 - t) * ca.g + t * cb.g)) < 1e-12);
                QVERIFY(std::abs(cm.b - ((1 - t) * ca.b + t * cb.b)) < 1e-12);
            }
        }
        QCOMPARE(blendTransferFunctions(a, b, 0), a);
        QCOMPARE(blendTransferFunctions(a, b, 1), b);
        const TransferFunction w =
            blendTransferFunctions(TransferFunction::fromWindowLevel({40, 400}),
                                   TransferFunction::fromWindowLevel({300, 1000}), 0.5);
        QVERIFY(w.windowLevel());
        QCOMPARE(w.windowLevel()->level, 170.0);
        QCOMPARE(w.windowLevel()->width, 700.0);
    }

    // N frames from the first key to the last, each segment the same
    // number of frames apart, a key wherever the time is whole; the ROI,
    // the lens TF and the background blend; discrete settings are the
    // earlier key's.
    void framesSpreadEvenlyOverTheKeys() {
        Scene a = sceneWith(cameraAt({100, 0, 0})), b = sceneWith(cameraAt({0, 100, 0})),
              c = sceneWith(cameraAt({0, 0, 100}, {1, 0, 0}));
        a.roi = PixelRect{0, 0, 100, 100};
        b.roi = PixelRect{100, 50, 200, 100};
        b.lensTf = TransferFunction::fromWindowLevel({500, 100});
        b.background = {1, 1, 1};
        b.raysPerPixel = 4;
        const std::vector<Scene> frames = keyframeScenes({a, b, c}, 5);
        QCOMPARE(frames.size(), size_t(5));
        QCOMPARE(frames[0], a);
        QCOMPARE(frames[2], b);
        QCOMPARE(frames[4], c);
        QCOMPARE(*frames[1].camera, interpolateCamera(*a.camera, *b.camera, 0.5));
        QCOMPARE(*frames[3].camera, interpolateCamera(*b.camera, *c.camera, 0.5));
        QCOMPARE(*frames[1].roi, (PixelRect{50, 25, 150, 100}));
        QCOMPARE(frames[1].raysPerPixel, 1);
        QCOMPARE(frames[1].background.r, 0.5);
        QVERIFY(frames[1].lensTf);
        QCOMPARE(*frames[1].lensTf, blendTransferFunctions(a.tf, *b.lensTf, 0.5));
    }

    void keysOfAnotherVolumeOrSizeAreRefused() {
        const Scene a = sceneWith(cameraAt({100, 0, 0}));
        QVERIFY(keyframeMismatch({a}).contains("at least two"));
        QVERIFY(keyframeMismatch({a, a}).isEmpty());
        Scene other = a;
        other.volume = QStringLiteral("phantom:cenovix");
        QVERIFY(keyframeMismatch({a, other}).contains("one movie shows one volume"));
        Scene wide = a;
        wide.viewportWidth = 1000;
        QVERIFY(keyframeMismatch({a, wide}).contains("of one size"));
        Scene blind = a;
        blind.camera.reset();
        QVERIFY(keyframeMismatch({a, blind}).contains("keyframe 2 has no camera"));
    }

    void anOrbitTurnsOnceAboutTheViewUp() {
        const Scene a = sceneWith(cameraAt({100, 0, 0}));
        const std::vector<Scene> frames = orbitScenes(a, 4);
        QCOMPARE(frames.size(), size_t(4));
        QCOMPARE(frames[0], a);
        QVERIFY(std::abs(angleBetween(frames[1].camera->position, {0, 1, 0})) < 1e-6);
        QVERIFY(std::abs(angleBetween(frames[2].camera->position, {-1, 0, 0})) < 1e-6);
    }
};

QTEST_GUILESS_MAIN(TestKeyframes)
#include "tst_keyframes.moc"
