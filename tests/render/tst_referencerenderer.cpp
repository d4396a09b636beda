#include "CpuRayCaster.h"
#include "Phantom.h"
#include "ReferenceRenderer.h"

#include <QDir>
#include <QTemporaryDir>
#include <QTest>

#include <cmath>

using namespace fovea;

namespace {

Camera obliqueCamera(const Volume& v, double aspect) {
    double b[6];
    v.bounds(b);
    Camera c = resetCamera(b, aspect);
    azimuth(c, 30);
    elevation(c, 20);
    orthogonalizeViewUp(c);
    dolly(c, 1.6);
    return c;
}

} // namespace

class TestReferenceRenderer : public QObject {
    Q_OBJECT
  private slots:
    // The reference integrates a homogeneous slab to 1 - exp(-sigma L).
    void slabClosedForm() {
        Volume slab({2, 2, 11});
        std::fill(slab.data(), slab.data() + slab.voxelCount(), int16_t(100));
        const MinMaxBlocks blocks(slab);
        Camera c;
        c.parallel = true;
        c.parallelScale = 0.25;
        const double dt = 0.5;
        c.position = {0.5, 0.5, 10 + 10 * dt + dt / 16}; // reference samples (dt/8) never on a face
        c.focalPoint = {0.5, 0.5, 0};
        RayCastSettings s;
        s.sampleDistance = dt;
        ReferenceSettings r;
        const TransferFunction tf({{0, 0.2}}, {{0, {1, 1, 1}}});
        const FloatImage img = renderReference(slab, blocks, c, 4, 4, tf, s, r);
        const double expected = 1 - std::exp(std::log(0.8) * 10.0);
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 4; ++x)
                QVERIFY2(std::abs(double(img.at(x, y, 0)) - expected) < 1e-5,
                         qPrintable(QString("%1 vs %2").arg(img.at(x, y, 0)).arg(expected)));
    }

    // Error against the reference falls monotonically with rays per pixel and
    // with the step factor.
    void oversamplingConverges() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const MinMaxBlocks blocks(v);
        const TransferFunction tf = TransferFunction::fromWindowLevel({50, 350});
        const PreparedTransferFunction prepared(tf, v, blocks);
        const int w = 48, h = 32;
        const Camera c = obliqueCamera(v, double(w) / h);
        RayCastSettings s;
        s.sampleDistance = v.voxelDiagonal();
        const FloatImage ref = renderReference(v, blocks, c, w, h, tf, s, ReferenceSettings{});
        auto psnr = [&](int rpp, int step) {
            RayCastSettings o = s;
            o.raysPerPixel = rpp;
            o.stepFactor = step;
            std::vector<uint8_t> rgba(size_t(w * h * 4));
            CpuRayCaster(v, blocks).render(c, w, h, {0, 0, w, h}, prepared, o, rgba.data(), w * 4);
            return compareToReference(rgba.data(), w * 4, ref, {0, 0, w, h}).psnr;
        };
        const double p1 = psnr(1, 1), p4 = psnr(4, 1), p16 = psnr(16, 1);
        const double f2 = psnr(1, 2), f4 = psnr(1, 4);
        qInfo("PSNR vs reference: rpp 1/4/16: %.2f %.2f %.2f dB; step factor 1/2/4: %.2f %.2f %.2f dB",
              p1, p4, p16, p1, f2, f4);
        QVERIFY(p1 < p4);
        QVERIFY(p4 < p16);
        QVERIFY(p1 < f2);
        QVERIFY(f2 < f4);
    }

    void cacheReturnsTheSameImage() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const MinMaxBlocks blocks(v);
        const TransferFunction tf = TransferFunction::fromWindowLevel({50, 350});
        const Camera c = obliqueCamera(v, 1.5);
        RayCastSettings s;
        s.sampleDistance = 2.0;
        ReferenceSettings r;
        r.raysPerPixel = 1;
        r.stepDivisor = 2;
        QTemporaryDir dir;
        const FloatImage first = cachedReference(dir.path(), "tiny", v, blocks, c, 24, 16, tf, s, r);
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files).size(), 1);
        const FloatImage second = cachedReference(dir.path(), "tiny", v, blocks, c, 24, 16, tf, s, r);
        QVERIFY(first.rgb == second.rgb);
        s.background = {1, 1, 1}; // another scene, another entry
        cachedReference(dir.path(), "tiny", v, blocks, c, 24, 16, tf, s, r);
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files).size(), 2);
    }

    void psnrOfEqualImagesIsInfinite() {
        std::vector<uint8_t> a(4 * 4 * 4, 9);
        const ImageError e = compareImages(a.data(), 16, a.data(), 16, {0, 0, 4, 4});
        QVERIFY(std::isinf(e.psnr));
        QCOMPARE(e.maxError, 0.0);
    }
};

QTEST_GUILESS_MAIN(TestReferenceRenderer)
#include "tst_referencerenderer.moc"
