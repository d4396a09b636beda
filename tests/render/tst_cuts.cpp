// Crop box and clip planes (docs/DESIGN.md, "Cuts"): a cut narrows each
// ray's interval, so a constant field's opacity is the closed form of the
// kept length, the first and last samples at a cut are face samples there,
// every kernel, thread count and skipping choice gives the same bytes, the
// reference agrees, and a pick through a cut lands behind it.

#include "CpuRayCaster.h"
#include "Cuts.h"
#include "Phantom.h"
#include "ReferenceRenderer.h"
#include "RenderCheck.h"

#include <QTest>

#include <cmath>

using namespace fovea;
using test::Image;

namespace {

// v(i, j, k) = slope * i (a constant field for slope 0 plus `offset`).
Volume rampAlongX(int64_t nx, int slope, int offset = 0) {
    Volume v({nx, 4, 4});
    for (int64_t k = 0; k < 4; ++k)
        for (int64_t j = 0; j < 4; ++j)
            for (int64_t i = 0; i < nx; ++i)
                v.data()[i + nx * (j + 4 * k)] = int16_t(offset + slope * i);
    return v;
}

// A parallel view down +x, 2 mm high, centred on (y, z) = (1.5, 1.5).
Camera alongX() {
    Camera c;
    c.parallel = true;
    c.parallelScale = 1.0;
    c.focalPoint = {16, 1.5, 1.5};
    c.position = {-500, 1.5, 1.5};
    c.viewUp = {0, 0, 1};
    return c;
}

// White at opacity `alpha` everywhere.
TransferFunction constantTf(double alpha) {
    return TransferFunction({{-1000, alpha}, {3000, alpha}}, {{-1000, {1, 1, 1}}, {3000, {1, 1, 1}}});
}

// Opaque, grey from black at 0 to white at `top`.
TransferFunction greyRamp(double top) {
    return TransferFunction({{0, 1}, {top, 1}}, {{0, {0, 0, 0}}, {top, {1, 1, 1}}});
}

CropBox cropX(double lo, double hi) { return {{lo, -100, -100}, {hi, 100, 100}}; }

TransferFunction phantomTf() {
    return TransferFunction({{-200, 0}, {100, 0.4}, {1000, 0.9}},
                            {{-200, {0.2, 0.1, 0.1}}, {300, {1, 0.6, 0.4}}, {1000, {1, 1, 1}}});
}

// A crop box around the phantom's middle and a clip plane tilted through it.
Cuts phantomCuts(const Volume& v) {
    double b[6];
    v.bounds(b);
    Cuts cuts;
    CropBox box;
    for (int a = 0; a < 3; ++a) {
        const double span = b[2 * a + 1] - b[2 * a];
        box.lo[a] = b[2 * a] + 0.13 * span;
        box.hi[a] = b[2 * a + 1] - 0.21 * span;
    }
    cuts.crop = box;
    const Vec3 centre{(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2};
    cuts.clipPlanes.push_back({centre, normalized(Vec3{0.4, -0.7, 0.5})});
    return cuts;
}

int grey(const Image& img, int x, int y) { return img.at(x, y, 0); }

} // namespace

class TestCuts : public QObject {
    Q_OBJECT
  private slots:
    // A plane's section of a box: a square across an axis, a regular
    // hexagon across the diagonal, in order around it; nothing when it misses.
    void aPlaneCutsABoxInAPolygon() {
        const CropBox box{{0, 0, 0}, {2, 2, 2}};
        const std::vector<Vec3> square = planeSection({{1, 1, 0.5}, {0, 0, 3}}, box);
        QCOMPARE(square.size(), size_t(4));
        for (Vec3 p : square)
            QCOMPARE(p.z, 0.5);
        const std::vector<Vec3> hexagon = planeSection({{1, 1, 1}, {1, 1, 1}}, box);
        QCOMPARE(hexagon.size(), size_t(6));
        for (size_t i = 0; i < hexagon.size(); ++i) { // in order: neighbours one side apart
            QVERIFY(std::abs(norm(hexagon[i] - Vec3{1, 1, 1}) - std::sqrt(2.0)) < 1e-12);
            QVERIFY(std::abs(norm(hexagon[(i + 1) % 6] - hexagon[i]) - std::sqrt(2.0)) < 1e-12);
        }
        QVERIFY(planeSection({{5, 5, 5}, {0, 0, 1}}, box).empty());
        QCOMPARE(boxEdges().size(), size_t(12));
        for (auto [a, b] : boxEdges()) // each edge joins corners one axis apart
            QCOMPARE(norm(boxCorners(box.lo, box.hi)[size_t(a)] - boxCorners(box.lo, box.hi)[size_t(b)]), 2.0);
    }

    // A constant field of opacity a per mm, kept over length L, is
    // 1 - (1 - a)^L opaque: the sample lengths sum to the kept interval
    // exactly, wherever the cuts fall between samples.
    void aConstantFieldShowsTheKeptLength() {
        const double alpha = 0.05;
        const Volume v = rampAlongX(33, 0, 500);
        const Camera camera = alongX();
        const ViewRays rays(camera, 4, 4);
        for (int stepFactor : {1, 3})
            for (int phase = 0; phase < 10; ++phase) {
                RayCastSettings s;
                s.sampleDistance = 1.0;
                s.stepFactor = stepFactor;
                const double lo = 3 + 0.1 * phase, hi = 25.35 + 0.07 * phase;
                s.cuts.crop = cropX(lo, hi);
                // Tilted: keeps x + z >= 11.5 + 1.5, so the ray at z enters at 13 - z.
                s.cuts.clipPlanes.push_back({{11.5, 1.5, 1.5}, normalized(Vec3{1, 0, 1})});
                const Image img = test::renderCpu(v, constantTf(alpha), camera, 4, 4, s);
                for (int y = 0; y < 4; ++y)
                    for (int x = 0; x < 4; ++x) {
                        const double z = rays.through(x + 0.5, y + 0.5).origin.z;
                        const double length = hi - std::max(lo, 13.0 - z);
                        const double expected = 255 * (1 - std::pow(1 - alpha, length));
                        QVERIFY2(std::abs(grey(img, x, y) - expected) <= 1.0,
                                 qPrintable(QString("step factor %1, phase %2, pixel (%3, %4): %5, closed form %6")
                                                .arg(stepFactor).arg(phase).arg(x).arg(y)
                                                .arg(grey(img, x, y)).arg(expected)));
                    }
            }
    }

    // Along v = 20 x the ray's maximum behind a cut at x = c is 20 c, which
    // only a sample at the cut itself holds: the face sample. MinIP in front
    // of a cut likewise, for rays that enter at it.
    void theFirstAndLastSamplesAreOnTheCut() {
        const int slope = 20, n = 33;
        const double top = slope * (n - 1);
        const Volume v = rampAlongX(n, slope);
        for (int stepFactor : {1, 3})
            for (int phase = 0; phase < 10; ++phase) {
                const double c = 7 + 1.37 * phase;
                RayCastSettings s;
                s.stepFactor = stepFactor;
                s.blend = Blend::Mip;
                s.cuts.crop = cropX(-100, c);
                const Image mip = test::renderCpu(v, greyRamp(top), alongX(), 4, 4, s);
                s.blend = Blend::MinIp;
                s.cuts.crop.reset();
                s.cuts.clipPlanes = {{{c, 0, 0}, {1, 0, 0}}};
                const Image minip = test::renderCpu(v, greyRamp(top), alongX(), 4, 4, s);
                const double expected = 255 * c / (n - 1);
                for (const Image* img : {&mip, &minip})
                    QVERIFY2(std::abs(grey(*img, 2, 2) - expected) <= 1.0,
                             qPrintable(QString("%1, step factor %2, cut at %3: %4, closed form %5")
                                            .arg(img == &mip ? "MIP" : "MinIP").arg(stepFactor).arg(c)
                                            .arg(grey(*img, 2, 2)).arg(expected)));
            }
    }

    // A cut that keeps nothing shows the background; one that keeps the
    // whole box changes nothing a byte can show.
    void cutsThatKeepNothingOrEverything() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const Camera c = test::phantomCamera(v, 30, 20, 1.5);
        RayCastSettings s;
        s.background = {0.1, 0.2, 0.3};
        const Image whole = test::renderCpu(v, phantomTf(), c, 40, 30, s);
        double b[6];
        v.bounds(b);
        s.cuts.crop = CropBox{{b[0] - 1, b[2] - 1, b[4] - 1}, {b[1] + 1, b[3] + 1, b[5] + 1}};
        QVERIFY(test::renderCpu(v, phantomTf(), c, 40, 30, s).rgba == whole.rgba);
        s.cuts.crop = CropBox{{b[1] + 1, b[2], b[4]}, {b[1] + 2, b[3], b[5]}}; // beside the volume
        const Image none = test::renderCpu(v, phantomTf(), c, 40, 30, s);
        for (int y = 0; y < 30; ++y)
            for (int x = 0; x < 40; ++x)
                QCOMPARE(grey(none, x, y), 26); // 0.1 of 255, the background
    }

    // Every kernel, 1, 3 and 8 threads, skipping on and off, in composite
    // (post, shaded, pre-integrated) and MIP.
    void everyKernelThreadCountAndSkippingGivesTheSameBytes_data() {
        QTest::addColumn<int>("variant");
        QTest::newRow("post") << 0;
        QTest::newRow("shaded") << 1;
        QTest::newRow("preintegrated") << 2;
        QTest::newRow("mip") << 3;
    }
    void everyKernelThreadCountAndSkippingGivesTheSameBytes() {
        FOVEA_SKIP_UNLESS_SIMD();
        QFETCH(int, variant);
        const Volume v = makePhantom(PhantomSize::Tiny);
        const TransferFunction tf = phantomTf();
        const Camera c = test::phantomCamera(v, 37, 15, 1.5);
        RayCastSettings s;
        s.cuts = phantomCuts(v);
        s.shading.enabled = variant == 1;
        s.classification = variant == 2 ? Classification::Preintegrated : Classification::Post;
        s.blend = variant == 3 ? Blend::Mip : Blend::Composite;
        s.kernel = MarchKernel::Scalar;
        s.threads = 1;
        s.emptySpaceSkipping = false;
        RayCastStats plain;
        const Image reference = test::renderCpu(v, tf, c, 53, 37, s, &plain);
        s.emptySpaceSkipping = true;
        RayCastStats skipping;
        QVERIFY(test::renderCpu(v, tf, c, 53, 37, s, &skipping).rgba == reference.rgba);
        QVERIFY2(skipping.samples < plain.samples, qPrintable(QString("%1 of %2").arg(skipping.samples).arg(plain.samples)));
        for (MarchKernel kernel : kernelsOfThisCpu())
            for (int threads : {1, 3, 8}) {
                s.kernel = kernel;
                s.threads = threads;
                RayCastStats stats;
                QVERIFY2(test::renderCpu(v, tf, c, 53, 37, s, &stats).rgba == reference.rgba,
                         qPrintable(QString("%1, threads %2").arg(kernelName(kernel)).arg(threads)));
                QCOMPARE(stats.kernel, kernel);
            }
        s.raysPerPixel = 4;
        s.stepFactor = 2;
        std::string why;
        QVERIFY2(test::everyKernelGivesTheSameBytes(v, tf, c, 53, 37, s, &why), why.c_str());
    }

    // Against the reference, which cuts its rays in patient space on its own;
    // and the cut picture is not the whole one.
    void theReferenceAgrees_data() {
        QTest::addColumn<Blend>("blend");
        QTest::newRow("composite") << Blend::Composite;
        QTest::newRow("mip") << Blend::Mip;
    }
    void theReferenceAgrees() {
        QFETCH(Blend, blend);
        const Volume v = makePhantom(PhantomSize::Tiny);
        const MinMaxBlocks blocks(v);
        const TransferFunction tf = phantomTf();
        const Camera c = test::phantomCamera(v, 25, 10, 1.5);
        const int w = 60, h = 40;
        RayCastSettings s;
        s.blend = blend;
        s.raysPerPixel = 16;
        s.stepFactor = 2;
        s.cuts = phantomCuts(v);
        const Image img = test::renderCpu(v, tf, c, w, h, s);
        const FloatImage ref = renderReference(v, blocks, c, w, h, tf, s, ReferenceSettings{});
        const double db = compareToReference(img.rgba.data(), w * 4, ref, {0, 0, w, h}).psnr;
        QVERIFY2(db > 40, qPrintable(QString("%1 dB").arg(db)));
        s.cuts = {};
        const Image whole = test::renderCpu(v, tf, c, w, h, s);
        QVERIFY(compareImages(img.rgba.data(), w * 4, whole.rgba.data(), w * 4, {0, 0, w, h}).psnr < 30);
    }

    // Pixels outside the kept box's screen footprint are the background
    // without a ray: the bytes of marching every ray, zoomed out, turned,
    // parallel, from inside the volume, cropped, with 1 and 4 rays.
    void theFootprintChangesNoPixel() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const TransferFunction tf = phantomTf();
        double b[6];
        v.bounds(b);
        for (int view = 0; view < 5; ++view) {
            Camera c = test::phantomCamera(v, 30.0 * view, 10.0 * view - 15, 1.5);
            if (view == 1)
                dolly(c, 0.3); // small in the view: most pixels culled
            if (view == 2) {
                c.parallel = true;
                c.parallelScale = 0.8 * (b[3] - b[2]);
            }
            if (view == 3)
                c.position = 0.5 * (c.focalPoint + c.position) + 0.45 * (c.focalPoint - c.position); // inside the volume
            for (int rays : {1, 4})
                for (bool cropped : {false, true}) {
                    RayCastSettings s;
                    s.raysPerPixel = rays;
                    s.background = {0.1, 0.2, 0.3};
                    if (cropped)
                        s.cuts = phantomCuts(v);
                    s.footprintCulling = false;
                    const Image every = test::renderCpu(v, tf, c, 61, 41, s);
                    s.footprintCulling = true;
                    QVERIFY2(test::renderCpu(v, tf, c, 61, 41, s).rgba == every.rgba,
                             qPrintable(QString("view %1, %2 rays, %3").arg(view).arg(rays).arg(cropped ? "cropped" : "whole")));
                }
        }
    }

    // An opaque field cropped to x >= c: the pick lands on the cut face, not
    // on the volume's own face in front of it.
    void aPickThroughACutLandsBehindIt() {
        const Volume v = rampAlongX(33, 0, 500);
        const MinMaxBlocks blocks(v);
        const PreparedTransferFunction prepared(constantTf(0.6), v, blocks);
        RayCastSettings s;
        s.stepFactor = 4;
        const auto uncut = CpuRayCaster(v, blocks).pick(alongX(), 4, 4, 2, 2, prepared, s);
        QVERIFY(uncut);
        QVERIFY2(uncut->point.x < 1, qPrintable(QString::number(uncut->point.x)));
        s.cuts.crop = cropX(12.3, 100);
        const auto cut = CpuRayCaster(v, blocks).pick(alongX(), 4, 4, 2, 2, prepared, s);
        QVERIFY(cut);
        QVERIFY2(cut->point.x >= 12.3 - 1e-4 && cut->point.x < 12.3 + 1, qPrintable(QString::number(cut->point.x)));
    }

    // The crop box's faces, then the clip planes; in index space of a
    // volume with spacing and origin, a point kept in patient space is kept.
    void halfSpacesFollowTheGeometry() {
        Cuts cuts;
        cuts.crop = CropBox{{-10, 0, 5}, {10, 20, 6}};
        cuts.clipPlanes.push_back({{1, 2, 3}, normalized(Vec3{1, 1, 0})});
        QCOMPARE(cuts.planes().size(), size_t(7));
        Mat3 direction; // a rotation about z
        direction.m[0][0] = 0;
        direction.m[0][1] = -1;
        direction.m[1][0] = 1;
        direction.m[1][1] = 0;
        const Vec3 origin{-30, 4, 2}, spacing{0.5, 2, 1.5};
        const IndexCuts index = indexCuts(cuts, origin, direction, spacing);
        QCOMPARE(index.count, 7);
        for (int trial = 0; trial < 200; ++trial) {
            const double i[3] = {double(trial % 7) * 3.1, double(trial % 11) * 1.7, double(trial % 5) * 1.3};
            const Vec3 p = origin + direction * Vec3{i[0] * spacing.x, i[1] * spacing.y, i[2] * spacing.z};
            const std::vector<CutPlane> planes = cuts.planes();
            for (int k = 0; k < index.count; ++k) {
                const IndexHalfSpace& h = index.planes[size_t(k)];
                const double inIndex = h.a[0] * i[0] + h.a[1] * i[1] + h.a[2] * i[2] - h.b;
                const double inPatient = dot(planes[size_t(k)].normal, p - planes[size_t(k)].origin);
                QVERIFY(std::abs(inIndex - inPatient) < 1e-9);
            }
        }
    }
};

QTEST_GUILESS_MAIN(TestCuts)
#include "tst_cuts.moc"
