#include "ImageCheck.h"
#include "ObliqueSlice.h"
#include "Phantom.h"
#include "RenderCheck.h"
#include "ResliceBaseline.h"

#include <QTest>
#include <cmath>
#include <vector>

using namespace fovea;

namespace {

constexpr double Radians = 3.14159265358979323846 / 180.0;
const WindowLevel Window{50, 400};

// Every voxel holds an affine function of its index, which trilinear
// interpolation reproduces exactly anywhere inside.
constexpr double FieldA = 3, FieldB = 5, FieldC = 7, FieldD = -200;
Volume affineVolume(Dims d, Vec3 spacing, const Mat3& direction) {
    Volume v(d);
    for (int64_t k = 0; k < d.z; ++k)
        for (int64_t j = 0; j < d.y; ++j)
            for (int64_t i = 0; i < d.x; ++i)
                v.data()[v.grid().index(i, j, k)] =
                    int16_t(FieldA * double(i) + FieldB * double(j) + FieldC * double(k) + FieldD);
    v.spacing = spacing;
    v.direction = direction;
    v.origin = {-20, 13, 4};
    return v;
}


std::vector<uint8_t> oblique(const Volume& v, const SlicePlane& plane, double depth,
                             const SliceViewport& vp, SliceInterpolation interpolation, int w,
                             int h, const SliceSlab& slab = {}) {
    std::vector<uint8_t> grey(size_t(w * h), 7);
    renderObliqueSlice(v, plane, depth, vp, Window, interpolation, grey.data(), w, w, h, slab);
    return grey;
}

QImage imageOf(const std::vector<uint8_t>& grey, int w, int h) {
    QImage image(w, h, QImage::Format_Grayscale8);
    for (int y = 0; y < h; ++y)
        std::copy_n(grey.data() + size_t(y * w), w, image.scanLine(y));
    return image;
}

// The plane of `orientation` turned 30 degrees about the patient axis
// `about`, through the volume's centre.
struct Tilted {
    SlicePlane plane;
    double depth;
    SliceViewport viewport;
};
Tilted tilted(const Volume& v, SliceOrientation orientation, Vec3 about, double degrees, int w,
              int h) {
    const VolumeGeometry g = v.geometry();
    const SliceAxes axes = sliceAxes(g.direction, orientation);
    const Dims d = v.dims();
    const Vec3 centre =
        v.indexToWorld({0.5 * double(d.x - 1), 0.5 * double(d.y - 1), 0.5 * double(d.z - 1)});
    const SlicePlane plane =
        tiltedPlane(g, axes, rotationAbout(about, degrees * Radians), indexPlane(g, axes), centre);
    return {plane, planeCoordinates(plane, centre).depth, fitSlice(g, axes, w, h)};
}

} // namespace

class TestObliqueSlice : public QObject {
    Q_OBJECT
  private slots:
    // Untilted, a view's plane is its index plane: the same axes, letters and
    // millimetres as renderSlice's, to the bit.
    void untiltedIsTheIndexPlane() {
        Volume v = affineVolume({9, 7, 5}, {0.7, 1.1, 2.5}, Mat3{});
        v.direction.m[0][0] = -1; // an RAS-like x: the axial right is flipped
        const VolumeGeometry g = v.geometry();
        for (SliceOrientation o : AllSliceOrientations) {
            const SliceAxes axes = sliceAxes(g.direction, o);
            const SlicePlane index = indexPlane(g, axes);
            const SlicePlane same = tiltedPlane(g, axes, Mat3{}, index, {3, 4, 5});
            QCOMPARE(same.origin, index.origin);
            QCOMPARE(same.normal, index.normal);
            QVERIFY(planeEdgeLetters(index) == edgeLetters(g, axes));
            const SliceViewport vp = fitSlice(g, axes, 160, 120);
            const Vec3 ijk{2.25, 3.5, 1.75};
            const PlaneCoordinates at = planeCoordinates(index, v.indexToWorld(ijk));
            const auto xy = sliceScreenOf(g, axes, vp, ijk);
            QVERIFY(std::abs((at.u - vp.leftMm) / vp.mmPerPixel - xy[0]) < 1e-9);
            QVERIFY(std::abs((at.v - vp.topMm) / vp.mmPerPixel - xy[1]) < 1e-9);
        }
        QVERIFY(isUntilted(Mat3{}));
        QVERIFY(!isUntilted(rotationAbout({0, 0, 1}, 1e-9)));
    }

    // The resampling itself at 0 degrees, on a voxel plane: nearest gives the
    // gather's bytes, trilinear its bilinear values within one grey level.
    void resamplingAtZeroDegreesIsTheGather() {
        const Volume v = test::noisyVolume({23, 17, 11}, {0.9, 1.3, 2.0}, 777);
        const VolumeGeometry g = v.geometry();
        for (SliceOrientation o : AllSliceOrientations) {
            const SliceAxes axes = sliceAxes(g.direction, o);
            const SlicePlane plane = indexPlane(g, axes);
            const SliceViewport vp = fitSlice(g, axes, 173, 131);
            const int64_t slice = g.dims[axes.normal] / 2;
            const double depth = double(slice) * g.spacing[axes.normal];
            for (SliceInterpolation interpolation :
                 {SliceInterpolation::Nearest, SliceInterpolation::Linear}) {
                std::vector<uint8_t> gather(size_t(173 * 131));
                renderSlice(v, axes, slice, vp, Window, interpolation, gather.data(), 173, 173,
                            131);
                const std::vector<uint8_t> resampled =
                    oblique(v, plane, depth, vp, interpolation, 173, 131);
                int worst = 0;
                for (size_t i = 0; i < gather.size(); ++i)
                    worst = std::max(worst, std::abs(int(gather[i]) - int(resampled[i])));
                QVERIFY2(worst <= (interpolation == SliceInterpolation::Linear ? 1 : 0),
                         qPrintable(QStringLiteral("%1: %2 grey levels apart")
                                        .arg(sliceOrientationName(o))
                                        .arg(worst)));
            }
        }
    }

    // Trilinear interpolation of an affine field is the field: every pixel
    // of a plane tilted 30 degrees shows it (clamped at the edges), and the
    // pixels past half a voxel outside are black. A direction off the
    // patient axes checks the patient-to-index map.
    void anAffineFieldIsExactOnATiltedPlane() {
        const Mat3 direction = rotationAbout({1, 2, 0}, 17 * Radians);
        const Volume v = affineVolume({40, 30, 20}, {0.8, 1.0, 1.5}, direction);
        const GreyRamp ramp(v.valueMap, Window);
        for (SliceOrientation o : AllSliceOrientations) {
            const Tilted t = tilted(v, o, {1, 1, 0}, 30, 120, 100);
            const std::vector<uint8_t> grey =
                oblique(v, t.plane, t.depth, t.viewport, SliceInterpolation::Linear, 120, 100);
            int inside = 0;
            for (int y = 0; y < 100; ++y)
                for (int x = 0; x < 120; ++x) {
                    const double mpp = t.viewport.mmPerPixel;
                    const Vec3 p =
                        planePoint(t.plane, {t.viewport.leftMm + (x + 0.5) * mpp,
                                             t.viewport.topMm + (y + 0.5) * mpp, t.depth});
                    Vec3 ijk = v.worldToIndex(p);
                    bool in = true;
                    for (int a = 0; a < 3; ++a) {
                        const double n = double(v.dims()[a]);
                        in = in && ijk[a] >= -0.5 && ijk[a] < n - 0.5;
                        ijk[a] = std::clamp(ijk[a], 0.0, n - 1);
                    }
                    const int expected =
                        in ? ramp(float(FieldA * ijk.x + FieldB * ijk.y + FieldC * ijk.z + FieldD))
                           : 0;
                    const int got = grey[size_t(y * 120 + x)];
                    if (std::abs(got - expected) > 1)
                        QFAIL(qPrintable(QStringLiteral("%1 (%2, %3): %4, not %5")
                                             .arg(sliceOrientationName(o))
                                             .arg(x)
                                             .arg(y)
                                             .arg(got)
                                             .arg(expected)));
                    inside += in;
                }
            QVERIFY(inside > 3000); // the plane crosses the volume
        }
    }

    // A plane tilted 30 degrees agrees with VTK's vtkImageReslice on the
    // same pixel grid: trilinear and nearest, each view, on the phantom with
    // a direction off the patient axes.
    void thirtyDegreesAgreesWithVtkImageReslice() {
        Volume v = makePhantom(PhantomSize::Tiny);
        v.direction = rotationAbout({0, 1, 1}, 12 * Radians);
        test::ResliceBaseline vtk(v);
        constexpr int W = 200, H = 160;
        for (SliceOrientation o : AllSliceOrientations)
            for (SliceInterpolation interpolation :
                 {SliceInterpolation::Linear, SliceInterpolation::Nearest}) {
                const Tilted t = tilted(v, o, {1, 0, 1}, 30, W, H);
                const std::vector<uint8_t> fovea =
                    oblique(v, t.plane, t.depth, t.viewport, interpolation, W, H);
                std::vector<uint8_t> baseline(size_t(W * H));
                vtk.render(t.plane, t.depth, t.viewport, Window, interpolation, baseline.data(), W,
                           W, H);
                const QString name =
                    QStringLiteral("oblique-vs-vtk-%1-%2")
                        .arg(sliceOrientationName(o))
                        .arg(interpolation == SliceInterpolation::Linear ? "linear" : "nearest");
                const double need = interpolation == SliceInterpolation::Linear ? 50 : 45;
                const double db = test::psnr(imageOf(fovea, W, H), imageOf(baseline, W, H));
                qInfo("%s: %.1f dB", qPrintable(name), db);
                const auto lit =
                    std::count_if(fovea.begin(), fovea.end(), [](uint8_t g) { return g > 0; });
                QVERIFY2(lit > W * H / 4, qPrintable(name + ": the plane misses the phantom"));
                QVERIFY(test::matches(imageOf(fovea, W, H), imageOf(baseline, W, H), need, name));
            }
    }

    // A slab on an oblique plane: its maximum (minimum) is the brightest
    // (darkest) of its planes pixel by pixel, each drawn alone.
    void anObliqueSlabIsTheExtremeOfItsPlanes() {
        const Volume v = test::noisyVolume({30, 26, 22}, {1.0, 1.0, 1.0}, 777);
        const Tilted t = tilted(v, SliceOrientation::Coronal, {0, 0, 1}, 25, 90, 80);
        const double step = obliqueStepMm(v.geometry());
        QCOMPARE(obliqueSlabPlanes(v.geometry(), 3 * step), int64_t(3));
        std::vector<std::vector<uint8_t>> planes;
        for (int k = -1; k <= 1; ++k)
            planes.push_back(oblique(v, t.plane, t.depth + k * step, t.viewport,
                                     SliceInterpolation::Linear, 90, 80));
        for (Blend mode : {Blend::Mip, Blend::MinIp}) {
            const std::vector<uint8_t> slab =
                oblique(v, t.plane, t.depth, t.viewport, SliceInterpolation::Linear, 90, 80,
                        {3 * step, mode});
            int differ = 0;
            for (size_t i = 0; i < slab.size(); ++i) {
                // A pixel outside the volume in one plane is black there and ignored by the slab.
                std::vector<int> in;
                for (const auto& p : planes)
                    if (p[i] != 0)
                        in.push_back(p[i]);
                const int expected =
                    in.empty() ? 0
                               : (mode == Blend::Mip ? *std::max_element(in.begin(), in.end())
                                                     : *std::min_element(in.begin(), in.end()));
                differ += int(slab[i]) != expected && slab[i] != 0 && expected != 0;
            }
            QCOMPARE(differ, 0);
            QVERIFY(slab != planes[1]);
        }
    }

    // The tilt turns the plane about the pivot: the pivot keeps its place on
    // the screen, the frame stays orthonormal and of the index plane's
    // handedness, and a turn about the patient's S axis keeps the coronal
    // view's superior up.
    void aTiltTurnsAboutThePivot() {
        const Volume v = affineVolume({20, 20, 20}, {1, 1, 1}, Mat3{});
        const VolumeGeometry g = v.geometry();
        const SliceAxes axes = sliceAxes(g.direction, SliceOrientation::Coronal);
        const SlicePlane index = indexPlane(g, axes);
        const Vec3 pivot{-12, 20, 10};
        const SlicePlane turned =
            tiltedPlane(g, axes, rotationAbout({0, 0, 1}, 30 * Radians), index, pivot);
        const PlaneCoordinates before = planeCoordinates(index, pivot),
                               after = planeCoordinates(turned, pivot);
        QVERIFY(std::abs(before.u - after.u) < 1e-9 && std::abs(before.v - after.v) < 1e-9);
        QVERIFY(std::abs(after.depth) <
                1e-9); // the tilted origin lies in the plane through the pivot
        QVERIFY(std::abs(dot(turned.right, turned.down)) < 1e-12);
        QVERIFY(std::abs(dot(turned.right, turned.normal)) < 1e-12);
        QVERIFY(std::abs(norm(turned.right) - 1) < 1e-12 &&
                std::abs(norm(turned.down) - 1) < 1e-12);
        QVERIFY(dot(cross(turned.right, turned.down), turned.normal) *
                    dot(cross(index.right, index.down), index.normal) >
                0);
        QVERIFY(std::abs(dot(turned.down, index.down) - 1) < 1e-12); // superior still up
        QVERIFY(std::abs(tiltDegrees(g, axes, turned) - 30) < 1e-9);
        QCOMPARE(QString::fromStdString(planeEdgeLetters(turned).top), QStringLiteral("S"));
    }

    // Far off the volume every pixel is black.
    void aPlaneOutsideTheVolumeIsBlack() {
        const Volume v = test::noisyVolume({10, 10, 10}, {1, 1, 1}, 777);
        const Tilted t = tilted(v, SliceOrientation::Axial, {1, 0, 0}, 30, 40, 40);
        const std::vector<uint8_t> grey =
            oblique(v, t.plane, t.depth + 1e4, t.viewport, SliceInterpolation::Linear, 40, 40);
        QVERIFY(std::all_of(grey.begin(), grey.end(), [](uint8_t g) { return g == 0; }));
    }
};

QTEST_APPLESS_MAIN(TestObliqueSlice)
#include "tst_obliqueslice.moc"
