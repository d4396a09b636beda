// Projection modes (docs/DESIGN.md, "Projection modes"): MIP finds a single
// bright voxel at every sub-voxel phase of the ray, MinIP a dark one, the
// mean of a linear field is its closed-form mean; every kernel, thread
// count and skipping choice gives the same bytes; the reference agrees.

#include "CpuRayCaster.h"
#include "Phantom.h"
#include "ReferenceRenderer.h"
#include "RenderCheck.h"

#include <QTest>

#include <cmath>

Q_DECLARE_METATYPE(fovea::Blend)

using namespace fovea;
using test::Image;

namespace {

constexpr int Peak = 1000;

// A 17^3 volume of `background` with voxel (8, 8, 8) at `spot`, its voxel 0
// at x = originX.
Volume oneVoxel(int background, int spot, double originX) {
    Volume v({17, 17, 17});
    v.origin = {originX, 0, 0};
    std::fill(v.data(), v.data() + v.voxelCount(), int16_t(background));
    v.data()[8 + 17 * (8 + 17 * 8)] = int16_t(spot);
    return v;
}

// v(i, j, k) = slope * i.
Volume rampAlongX(int64_t nx, int slope, double originX) {
    Volume v({nx, 4, 4});
    v.origin = {originX, 0, 0};
    for (int64_t k = 0; k < 4; ++k)
        for (int64_t j = 0; j < 4; ++j)
            for (int64_t i = 0; i < nx; ++i)
                v.data()[i + nx * (j + 4 * k)] = int16_t(slope * i);
    return v;
}

// A parallel view down +x, `height` mm high, centred on (y, z).
Camera alongX(double y, double z, double height) {
    Camera c;
    c.parallel = true;
    c.parallelScale = height / 2;
    c.focalPoint = {8, y, z};
    c.position = {-500, y, z};
    c.viewUp = {0, 0, 1};
    return c;
}

// Opaque everywhere, grey from black at 0 to white at `top`: a pixel's grey
// is 255 * value / top.
TransferFunction greyRamp(double top) {
    return TransferFunction({{0, 1}, {top, 1}}, {{0, {0, 0, 0}}, {top, {1, 1, 1}}});
}

RayCastSettings projecting(Blend blend) {
    RayCastSettings s;
    s.blend = blend;
    return s;
}

TransferFunction phantomTf() {
    return TransferFunction({{-200, 0}, {100, 0.4}, {1000, 0.9}}, {{-200, {0.2, 0.1, 0.1}}, {300, {1, 0.6, 0.4}}, {1000, {1, 1, 1}}});
}

} // namespace

class TestProjection : public QObject {
    Q_OBJECT
  private slots:
    // Along a ray at (dy, dz) from the voxel's centre the trilinear field
    // peaks at P = Peak (1 - |dy|)(1 - |dz|) as the ray crosses x = 8, and
    // falls linearly either side, so the nearest sample of step dt holds at
    // least P (1 - dt / 2). MinIP of a dark voxel in bright mirrors it.
    void aSingleVoxelIsFoundAtEveryPhase_data() {
        QTest::addColumn<Blend>("blend");
        QTest::addColumn<int>("stepFactor");
        QTest::newRow("mip") << Blend::Mip << 1;
        QTest::newRow("mip step 8") << Blend::Mip << 8;
        QTest::newRow("minip") << Blend::MinIp << 1;
        QTest::newRow("minip step 8") << Blend::MinIp << 8;
    }
    void aSingleVoxelIsFoundAtEveryPhase() {
        QFETCH(Blend, blend);
        QFETCH(int, stepFactor);
        const bool bright = blend == Blend::Mip;
        const int w = 8, h = 8;
        const Camera camera = alongX(8, 8, 1.0); // pixel centres within half a voxel of (8, 8)
        const ViewRays rays(camera, w, h);
        const double dt = 1.0 / stepFactor;
        for (int phase = 0; phase < 10; ++phase) {
            const Volume v = oneVoxel(bright ? 0 : Peak, bright ? Peak : 0, 0.1 * phase);
            RayCastSettings s = projecting(blend);
            s.stepFactor = stepFactor;
            const Image img = test::renderCpu(v, greyRamp(Peak), camera, w, h, s);
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    const Ray ray = rays.through(x + 0.5, y + 0.5);
                    const double p = Peak * (1 - std::abs(ray.origin.y - 8)) * (1 - std::abs(ray.origin.z - 8));
                    const double hi = bright ? p : Peak - p * (1 - dt / 2), lo = bright ? p * (1 - dt / 2) : Peak - p;
                    const int grey = img.at(x, y, 0);
                    QVERIFY2(grey >= std::floor(255 * lo / Peak) - 1 && grey <= std::ceil(255 * hi / Peak) + 1,
                             qPrintable(QString("phase %1 pixel (%2, %3): %4, closed form %5..%6")
                                            .arg(phase).arg(x).arg(y).arg(grey).arg(255 * lo / Peak).arg(255 * hi / Peak)));
                }
        }
    }

    // The mean of a linear field over the ray's inside is its middle value,
    // whatever the phase of the samples against the faces.
    void theMeanOfALinearFieldIsItsMiddle() {
        const int slope = 20, n = 31;
        const double top = slope * (n - 1);
        Camera camera = alongX(1.5, 1.5, 2.0);
        camera.focalPoint.x = 15;
        for (int stepFactor : {1, 3})
            for (int phase = 0; phase < 10; ++phase) {
                const Volume v = rampAlongX(n, slope, 0.1 * phase);
                RayCastSettings s = projecting(Blend::Average);
                s.stepFactor = stepFactor;
                const Image img = test::renderCpu(v, greyRamp(top), camera, 4, 4, s);
                QVERIFY2(std::abs(img.at(2, 2, 0) - 127.5) <= 1.5,
                         qPrintable(QString("step factor %1 phase %2: %3").arg(stepFactor).arg(phase).arg(img.at(2, 2, 0))));
            }
    }

    // MIP and MinIP jump blocks that cannot change the extreme; stopped at
    // the flat top of a ramp, a ray reads less. Neither changes a byte.
    void skippingAndStoppingChangeNoPixel_data() {
        QTest::addColumn<Blend>("blend");
        QTest::newRow("mip") << Blend::Mip;
        QTest::newRow("minip") << Blend::MinIp;
        QTest::newRow("average") << Blend::Average;
    }
    void skippingAndStoppingChangeNoPixel() {
        QFETCH(Blend, blend);
        const Volume v = makePhantom(PhantomSize::Tiny);
        for (const TransferFunction& tf : {phantomTf(), TransferFunction::fromWindowLevel({400, 1000})})
            for (double az : {0.0, 33.0}) {
                const Camera c = test::phantomCamera(v, az, 20, 1.5);
                RayCastSettings s = projecting(blend);
                s.emptySpaceSkipping = false;
                s.threads = 1;
                RayCastStats plain, skipping;
                const Image reference = test::renderCpu(v, tf, c, 61, 41, s, &plain);
                QCOMPARE(plain.skips, int64_t(0));
                s.emptySpaceSkipping = true;
                const Image skipped = test::renderCpu(v, tf, c, 61, 41, s, &skipping);
                QVERIFY(skipped.rgba == reference.rgba);
                if (blend != Blend::Average) // it reads every sample
                    QVERIFY2(skipping.samples < plain.samples,
                             qPrintable(QString("%1 of %2 samples").arg(skipping.samples).arg(plain.samples)));
            }
    }

    // Every kernel, 1, 3 and 8 threads, 1 and 4 rays, step factors.
    void everyKernelAndThreadCountGivesTheSameBytes_data() { skippingAndStoppingChangeNoPixel_data(); }
    void everyKernelAndThreadCountGivesTheSameBytes() {
        FOVEA_SKIP_UNLESS_SIMD();
        QFETCH(Blend, blend);
        const Volume v = makePhantom(PhantomSize::Tiny);
        const TransferFunction tf = phantomTf();
        for (double az : {0.0, 41.0}) {
            const Camera c = test::phantomCamera(v, az, 15, 1.5);
            RayCastSettings s = projecting(blend);
            s.stepFactor = az > 0 ? 3 : 1;
            s.kernel = MarchKernel::Scalar;
            s.threads = 1;
            const Image reference = test::renderCpu(v, tf, c, 53, 37, s);
            for (MarchKernel kernel : kernelsOfThisCpu())
                for (int threads : {1, 3, 8}) {
                    s.kernel = kernel;
                    s.threads = threads;
                    RayCastStats stats;
                    QVERIFY2(test::renderCpu(v, tf, c, 53, 37, s, &stats).rgba == reference.rgba,
                             qPrintable(QString("%1, az %2, threads %3").arg(kernelName(kernel)).arg(az).arg(threads)));
                    QCOMPARE(stats.kernel, kernel);
                }
            s.raysPerPixel = 4;
            s.emptySpaceSkipping = az > 0;
            std::string why;
            QVERIFY2(test::everyKernelGivesTheSameBytes(v, tf, c, 53, 37, s, &why), why.c_str());
        }
    }

    // Against the reference (the extreme or mean at dt / 8, 16 rays), and
    // unlike composite: a projection is not the composite picture.
    void theReferenceAgrees_data() { skippingAndStoppingChangeNoPixel_data(); }
    void theReferenceAgrees() {
        QFETCH(Blend, blend);
        const Volume v = makePhantom(PhantomSize::Tiny);
        const MinMaxBlocks blocks(v);
        const TransferFunction tf = TransferFunction::fromWindowLevel({400, 1200});
        const Camera c = test::phantomCamera(v, 25, 10, 1.5);
        const int w = 60, h = 40;
        RayCastSettings s = projecting(blend);
        s.raysPerPixel = 16;
        s.stepFactor = 2;
        const Image img = test::renderCpu(v, tf, c, w, h, s);
        const FloatImage ref = renderReference(v, blocks, c, w, h, tf, s, ReferenceSettings{});
        const double db = compareToReference(img.rgba.data(), w * 4, ref, {0, 0, w, h}).psnr;
        QVERIFY2(db > 40, qPrintable(QString("%1 dB").arg(db)));
        const Image composite = test::renderCpu(v, tf, c, w, h, RayCastSettings{});
        QVERIFY(compareImages(img.rgba.data(), w * 4, composite.rgba.data(), w * 4, {0, 0, w, h}).psnr < 30);
    }

    // A pick in MIP lands where the ray's maximum lies: on the bright voxel.
    void aMipPickLandsOnTheMaximum() {
        const Volume v = oneVoxel(0, Peak, 0);
        const MinMaxBlocks blocks(v);
        const PreparedTransferFunction prepared(greyRamp(Peak), v, blocks);
        const Camera camera = alongX(8, 8, 1.0);
        RayCastSettings s = projecting(Blend::Mip);
        s.stepFactor = 4;
        const auto picked = CpuRayCaster(v, blocks).pick(camera, 8, 8, 4, 4, prepared, s);
        QVERIFY(picked);
        QVERIFY2(std::abs(picked->point.x - 8) <= 0.125 + 1e-6, qPrintable(QString::number(picked->point.x)));
        s.blend = Blend::Average; // no one sample makes a mean
        QVERIFY(!CpuRayCaster(v, blocks).pick(camera, 8, 8, 4, 4, prepared, s));
    }

    void namesRoundTrip() {
        for (Blend b : {Blend::Composite, Blend::Mip, Blend::MinIp, Blend::Average})
            QCOMPARE(blendFromName(blendName(b)), std::optional<Blend>(b));
        QVERIFY(!blendFromName("max"));
    }
};

QTEST_GUILESS_MAIN(TestProjection)
#include "tst_projection.moc"
