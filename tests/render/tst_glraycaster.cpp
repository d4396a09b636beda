// The GL context pass against the CPU pass: same optics, same pixels (to
// 45 dB), exact skipping, and the failure paths (out of memory, lost
// context, a shader that does not compile). Runs under Xvfb on llvmpipe.

#include "ContextPass.h"
#include "CpuRayCaster.h"
#include "GlContext.h"
#include "GlRayCaster.h"
#include "ImageCheck.h"
#include "Phantom.h"

#include <QTest>

#include <atomic>
#include <thread>

#include <memory>

Q_DECLARE_METATYPE(fovea::Blend)
Q_DECLARE_METATYPE(fovea::Classification)

using namespace fovea;

namespace {

constexpr double MinPsnr = 45.0;
constexpr int Width = 160, Height = 120;

TransferFunction angioTf() {
    return TransferFunction({{-1000, 0}, {150, 0}, {250, 0.3}, {600, 0.6}, {1200, 0.9}},
                            {{-1000, {0, 0, 0}}, {200, {0.8, 0.2, 0.1}}, {600, {1, 0.9, 0.8}}, {1200, {1, 1, 1}}});
}

Camera viewOf(const Volume& v, double az, double el, bool parallel, double dollyFactor = 1.0) {
    double b[6];
    v.bounds(b);
    Camera c;
    c.parallel = parallel;
    c = resetCamera(b, double(Width) / Height, c);
    azimuth(c, az);
    elevation(c, el);
    orthogonalizeViewUp(c);
    dolly(c, dollyFactor);
    return c;
}

RayCastSettings settingsFor(const Volume& v) {
    RayCastSettings s;
    s.sampleDistance = norm(v.spacing) * 0.8;
    s.background = {0.1, 0.2, 0.3};
    return s;
}

QImage cpuFrame(const Volume& v, const TransferFunction& tf, const Camera& camera, const RayCastSettings& s) {
    const MinMaxBlocks blocks(v);
    const PreparedTransferFunction prepared(tf, v, blocks);
    QImage image(Width, Height, QImage::Format_RGBA8888);
    CpuRayCaster(v, blocks).render(camera, Width, Height, {0, 0, Width, Height}, prepared, s, image.bits(),
                                   image.bytesPerLine());
    return image;
}

} // namespace

class TestGlRayCaster : public QObject {
    Q_OBJECT
    std::shared_ptr<const Volume> m_tiny;
    std::unique_ptr<OffscreenGl> m_gl;

  private slots:
    void initTestCase() {
        m_tiny = std::make_shared<const Volume>(makePhantom(PhantomSize::Tiny));
        m_gl = std::make_unique<OffscreenGl>();
        const GlLimits limits = queryGlLimits();
        qInfo("GL renderer: %s, max 3-D texture %d", qPrintable(limits.renderer), limits.maxTexture3D);
        QVERIFY(limits.maxTexture3D >= 256);
    }

    void fullScaleMatchesTheCpuPass_data() {
        QTest::addColumn<bool>("angio");
        QTest::addColumn<double>("az");
        QTest::addColumn<double>("el");
        QTest::addColumn<bool>("parallel");
        QTest::addColumn<double>("dollyFactor");
        QTest::addColumn<bool>("shaded");
        QTest::addColumn<bool>("preintegrated");
        for (const bool pre : {false, true})
            for (const bool shaded : {false, true}) {
                const QString suffix = QString(shaded ? ", shaded" : "") + (pre ? ", preintegrated" : "");
                auto row = [&](const char* name) -> QTestData& { return QTest::newRow(qPrintable(name + suffix)); };
                row("window, front") << false << 0.0 << 0.0 << false << 1.0 << shaded << pre;
                row("window, oblique") << false << 30.0 << 20.0 << false << 1.3 << shaded << pre;
                row("angio, oblique") << true << -40.0 << 25.0 << false << 1.0 << shaded << pre;
                row("angio, parallel") << true << 60.0 << -15.0 << true << 1.0 << shaded << pre;
                row("angio, camera inside") << true << 10.0 << 5.0 << false << 8.0 << shaded << pre;
                row("along an axis") << true << 90.0 << 0.0 << false << 1.0 << shaded << pre;
            }
    }
    void fullScaleMatchesTheCpuPass() {
        QFETCH(bool, angio);
        QFETCH(double, az);
        QFETCH(double, el);
        QFETCH(bool, parallel);
        QFETCH(double, dollyFactor);
        QFETCH(bool, shaded);
        QFETCH(bool, preintegrated);
        const TransferFunction tf = angio ? angioTf() : TransferFunction::fromWindowLevel({50, 350});
        const Camera camera = viewOf(*m_tiny, az, el, parallel, dollyFactor);
        RayCastSettings s = settingsFor(*m_tiny);
        s.shading.enabled = shaded;
        if (shaded && az < 0) // and gradient opacity: edges more than flat tissue
            s.shading.gradientOpacity = {{0, 0.2}, {100, 1}};
        if (preintegrated) { // near-opaque: the steep case pre-integration is for
            s.classification = Classification::Preintegrated;
            s.opacityUnitDistance = angio ? 0.05 : 1.0;
        }
        ContextPass pass(m_tiny);
        QVERIFY(pass.build(int64_t(1) << 30, queryGlLimits().maxTexture3D));
        QCOMPARE(pass.scale().factor, 1.0);
        pass.setTransferFunction(tf);
        pass.render(camera, Width, Height, s);
        const QImage gpu = pass.readFrame();
        const QImage cpu = cpuFrame(*m_tiny, tf, camera, s);
        RayCastSettings unshaded = s;
        unshaded.shading.enabled = false;
        RayCastSettings post = s;
        post.classification = Classification::Post;
        qInfo("GPU vs CPU: %.2f dB (CPU vs unshaded CPU %.2f dB, vs post-classified CPU %.2f dB)", test::psnr(gpu, cpu),
              test::psnr(cpu, cpuFrame(*m_tiny, tf, camera, unshaded)), test::psnr(gpu, cpuFrame(*m_tiny, tf, camera, post)));
        QVERIFY(test::matches(gpu, cpu, MinPsnr, QStringLiteral("gl-full-%1").arg(QTest::currentDataTag()).replace(' ', '_').replace(',', "")));
    }

    // The shader hashes the same pixels to the same starts as the CPU pass:
    // jittered frames agree as closely as plain ones, and far better than a
    // jittered frame agrees with a plain one (at this step the jitter moves
    // the picture by much more than the passes differ).
    void jitterMatchesTheCpuPass_data() {
        QTest::addColumn<bool>("parallel");
        QTest::addColumn<int>("blend");
        QTest::newRow("perspective") << false << int(Blend::Composite);
        QTest::newRow("parallel") << true << int(Blend::Composite);
        QTest::newRow("mip") << false << int(Blend::Mip);
    }
    void jitterMatchesTheCpuPass() {
        QFETCH(bool, parallel);
        QFETCH(int, blend);
        const Camera camera = viewOf(*m_tiny, 30, 20, parallel, 1.3);
        RayCastSettings s = settingsFor(*m_tiny);
        s.sampleDistance *= 2.5; // coarse: where jitter shows
        s.blend = Blend(blend);
        s.rayJitter = true;
        ContextPass pass(m_tiny);
        QVERIFY(pass.build(int64_t(1) << 30, queryGlLimits().maxTexture3D));
        pass.setTransferFunction(angioTf());
        pass.render(camera, Width, Height, s);
        const QImage gpu = pass.readFrame();
        const QImage cpu = cpuFrame(*m_tiny, angioTf(), camera, s);
        RayCastSettings plain = s;
        plain.rayJitter = false;
        const double apart = test::psnr(gpu, cpuFrame(*m_tiny, angioTf(), camera, plain));
        qInfo("jittered GPU vs jittered CPU %.2f dB, vs plain CPU %.2f dB", test::psnr(gpu, cpu), apart);
        QVERIFY(test::matches(gpu, cpu, MinPsnr, QStringLiteral("gl-jitter-%1").arg(QTest::currentDataTag())));
        QVERIFY2(apart < test::psnr(gpu, cpu) - 10, qPrintable(QString::number(apart)));
    }

    void downsampledMatchesTheCpuPassOnTheSameVolume_data() {
        QTest::addColumn<bool>("shaded");
        QTest::addColumn<bool>("preintegrated");
        QTest::newRow("unshaded") << false << false;
        QTest::newRow("shaded") << true << false;
        QTest::newRow("preintegrated") << false << true;
        QTest::newRow("shaded, preintegrated") << true << true;
    }
    void downsampledMatchesTheCpuPassOnTheSameVolume() {
        QFETCH(bool, shaded);
        QFETCH(bool, preintegrated);
        const TransferFunction tf = angioTf();
        const Camera camera = viewOf(*m_tiny, 30, 20, false);
        RayCastSettings s = settingsFor(*m_tiny);
        s.shading.enabled = shaded; // from the context volume's own gradients, at its spacing
        s.classification = preintegrated ? Classification::Preintegrated : Classification::Post;
        ContextPass pass(m_tiny);
        QVERIFY(pass.build(m_tiny->byteCount() / 4, 2048));
        QVERIFY(pass.scale().factor < 0.7);
        pass.setTransferFunction(tf);
        pass.render(camera, Width, Height, s);
        const QImage gpu = pass.readFrame();
        const QImage cpu = cpuFrame(makeContextVolume(*m_tiny, pass.scale()), tf, camera, s);
        qInfo("s = %.3f, context %lld x %lld x %lld: GPU vs CPU on it %.2f dB", pass.scale().factor,
              qlonglong(pass.scale().dims.x), qlonglong(pass.scale().dims.y), qlonglong(pass.scale().dims.z),
              test::psnr(gpu, cpu));
        QVERIFY(test::matches(gpu, cpu, MinPsnr, QStringLiteral("gl-downsampled-%1").arg(QTest::currentDataTag())));
    }

    void skippingNeverChangesAPixel_data() {
        QTest::addColumn<bool>("preintegrated");
        QTest::newRow("post") << false;
        QTest::newRow("preintegrated") << true;
    }
    void skippingNeverChangesAPixel() {
        QFETCH(bool, preintegrated);
        ContextPass pass(m_tiny);
        QVERIFY(pass.build(int64_t(1) << 30, 2048));
        pass.setTransferFunction(angioTf());
        RayCastSettings s = settingsFor(*m_tiny);
        s.classification = preintegrated ? Classification::Preintegrated : Classification::Post;
        const Camera camera = viewOf(*m_tiny, 25, 35, false);
        pass.render(camera, Width, Height, s);
        const QImage skipped = pass.readFrame();
        s.emptySpaceSkipping = false;
        pass.render(camera, Width, Height, s);
        QCOMPARE(skipped, pass.readFrame());
    }

    // MIP, MinIP and the mean as the CPU pass makes them, in their own
    // variant, and block skipping changes no pixel.
    void projectionsMatchTheCpuPass_data() {
        QTest::addColumn<Blend>("blend");
        QTest::addColumn<bool>("angio");
        QTest::addColumn<double>("az");
        for (Blend b : {Blend::Mip, Blend::MinIp, Blend::Average}) {
            QTest::newRow(qPrintable(QString("%1, window").arg(blendName(b)))) << b << false << 30.0;
            QTest::newRow(qPrintable(QString("%1, angio").arg(blendName(b)))) << b << true << -50.0;
        }
    }
    void projectionsMatchTheCpuPass() {
        QFETCH(Blend, blend);
        QFETCH(bool, angio);
        QFETCH(double, az);
        const TransferFunction tf = angio ? angioTf() : TransferFunction::fromWindowLevel({300, 1200});
        const Camera camera = viewOf(*m_tiny, az, 20, false);
        RayCastSettings s = settingsFor(*m_tiny);
        s.blend = blend;
        s.shading.enabled = true; // a projection is never shaded
        GlRayCaster gl;
        gl.uploadVolume(*m_tiny);
        const MinMaxBlocks blocks(*m_tiny);
        const PreparedTransferFunction prepared(tf, *m_tiny, blocks);
        gl.uploadClassification(prepared, s.sampleDistance / s.opacityUnitDistance, Classification::Preintegrated,
                                blend);
        gl.render(camera, Width, Height, s);
        QCOMPARE(gl.lastFeatures().blend, blend);
        QVERIFY(!gl.lastFeatures().gradient && !gl.lastFeatures().preintegrated);
        const QImage gpu = gl.readFrame();
        const QImage cpu = cpuFrame(*m_tiny, tf, camera, s);
        qInfo("GPU vs CPU: %.2f dB", test::psnr(gpu, cpu));
        QVERIFY(test::matches(gpu, cpu, MinPsnr,
                              QStringLiteral("gl-projection-%1").arg(QTest::currentDataTag()).replace(' ', '_').replace(',', "")));
        s.emptySpaceSkipping = false;
        gl.render(camera, Width, Height, s);
        QCOMPARE(gl.readFrame(), gpu);
    }

    // A crop box and a tilted clip plane, in composite (shaded,
    // pre-integrated) and MIP, as the CPU pass cuts them, in the variant
    // with the cuts (FOVEA_CUTS) and only there.
    void cutsMatchTheCpuPass_data() {
        QTest::addColumn<Blend>("blend");
        QTest::addColumn<bool>("shaded");
        QTest::addColumn<Classification>("classification");
        QTest::newRow("post") << Blend::Composite << false << Classification::Post;
        QTest::newRow("shaded preintegrated") << Blend::Composite << true << Classification::Preintegrated;
        QTest::newRow("mip") << Blend::Mip << false << Classification::Post;
    }
    void cutsMatchTheCpuPass() {
        QFETCH(Blend, blend);
        QFETCH(bool, shaded);
        QFETCH(Classification, classification);
        const TransferFunction tf = blend == Blend::Mip ? TransferFunction::fromWindowLevel({300, 1200}) : angioTf();
        const Camera camera = viewOf(*m_tiny, 35, 25, false);
        RayCastSettings s = settingsFor(*m_tiny);
        s.blend = blend;
        s.shading.enabled = shaded;
        s.classification = classification;
        double b[6];
        m_tiny->bounds(b);
        const Vec3 lo{b[0], b[2], b[4]}, hi{b[1], b[3], b[5]};
        s.cuts.crop = CropBox{lo + 0.15 * (hi - lo), hi - 0.3 * (hi - lo)};
        s.cuts.clipPlanes.push_back({0.5 * (lo + hi), normalized(Vec3{-0.3, 0.8, 0.5})});
        GlRayCaster gl;
        gl.uploadVolume(*m_tiny);
        const MinMaxBlocks blocks(*m_tiny);
        const PreparedTransferFunction prepared(tf, *m_tiny, blocks);
        gl.uploadClassification(prepared, s.sampleDistance / s.opacityUnitDistance, classification, blend);
        gl.render(camera, Width, Height, s);
        QVERIFY(gl.lastFeatures().cuts);
        const QImage gpu = gl.readFrame();
        const QImage cpu = cpuFrame(*m_tiny, tf, camera, s);
        qInfo("GPU vs CPU: %.2f dB", test::psnr(gpu, cpu));
        QVERIFY(test::matches(gpu, cpu, MinPsnr, QStringLiteral("gl-cuts-%1").arg(QTest::currentDataTag()).replace(' ', '_')));
        s.cuts = {};
        gl.render(camera, Width, Height, s);
        QVERIFY(!gl.lastFeatures().cuts);
        QVERIFY(test::psnr(gl.readFrame(), gpu) < 30); // the cut mattered
    }

    void outOfMemoryRetriesWithASmallerContext() {
        ContextPass pass(m_tiny);
        QVERIFY(pass.build(int64_t(1) << 30, 2048));
        pass.setTransferFunction(angioTf());
        GlRayCaster::injectAllocationFailures(2);
        pass.render(viewOf(*m_tiny, 0, 0, false), Width, Height, settingsFor(*m_tiny));
        QVERIFY(pass.scale().factor < 1.0);
        QCOMPARE(pass.warnings().size(), 2);
        QVERIFY2(pass.warnings().first().contains("rebuilt"), qPrintable(pass.warnings().first()));
        QVERIFY(pass.readFrame().pixel(Width / 2, Height / 2) != qRgb(25, 51, 76)); // the body, not background
    }

    void outOfMemoryAtTheSmallestGridIsAnError() {
        ContextPass pass(m_tiny);
        QVERIFY(pass.build(64, 2048)); // 2 x 2 x 2 voxels = 16 bytes fit
        pass.setTransferFunction(angioTf());
        GlRayCaster::injectAllocationFailures(100);
        QVERIFY_THROWS_EXCEPTION(InputError, pass.render(viewOf(*m_tiny, 0, 0, false), Width, Height,
                                                         settingsFor(*m_tiny)));
        GlRayCaster::injectAllocationFailures(0);
    }

    void aLostContextIsRebuilt() {
        ContextPass pass(m_tiny);
        QVERIFY(pass.build(int64_t(1) << 30, 2048));
        pass.setTransferFunction(angioTf());
        const Camera camera = viewOf(*m_tiny, 30, 20, false);
        pass.render(camera, Width, Height, settingsFor(*m_tiny));
        const QImage before = pass.readFrame();
        QCOMPARE(pass.uploads(), 1);
        {
            auto other = std::make_unique<OffscreenGl>();
            pass.render(camera, Width, Height, settingsFor(*m_tiny));
            QCOMPARE(pass.uploads(), 2); // a new context gets its own copy
            QCOMPARE(pass.readFrame(), before);
            other.reset(); // destroyed: the pass drops what lived in it
        }
        m_gl->makeCurrent();
        pass.render(camera, Width, Height, settingsFor(*m_tiny));
        QCOMPARE(pass.uploads(), 3);
        QCOMPARE(pass.readFrame(), before);
    }

    // The context volume has no CPU copy: built with the GL context current
    // its slabs go straight into the texture; built on another thread they
    // queue (bounded, the GL thread taking them as the waker says) or wait
    // for the first frame. The frame is the same every way, and the same
    // after a lost context streams it again.
    void aStreamedContextIsTheSameEveryWay() {
        const int64_t budget = m_tiny->byteCount() / 4;
        const Camera camera = viewOf(*m_tiny, 30, 20, false);
        const RayCastSettings s = settingsFor(*m_tiny);
        ContextPass direct(m_tiny);
        QVERIFY(direct.build(budget, 2048));
        QVERIFY(direct.scale().factor < 0.7);
        QCOMPARE(direct.uploads(), 1); // uploaded by the build itself
        direct.setTransferFunction(angioTf());
        direct.render(camera, Width, Height, s);
        const QImage expected = direct.readFrame();

        ContextPass waiting(m_tiny);
        bool waitingBuilt = false;
        std::thread([&] { waitingBuilt = waiting.build(budget, 2048); }).join();
        QVERIFY(waitingBuilt);
        QCOMPARE(waiting.uploads(), 0);
        waiting.setTransferFunction(angioTf());
        waiting.render(camera, Width, Height, s);
        QCOMPARE(waiting.uploads(), 1);
        QCOMPARE(waiting.readFrame(), expected);

        ContextPass bounded(m_tiny);
        std::atomic<int> wakes{0};
        bounded.setUploadWaker([&] { ++wakes; }, 1); // at most one slab ahead
        std::atomic<bool> built{false};
        std::thread builder([&] {
            bounded.build(budget, 2048);
            built = true;
        });
        while (!built) {
            if (wakes.exchange(0) > 0)
                bounded.uploadPending();
            std::this_thread::yield();
        }
        builder.join();
        bounded.uploadPending();
        QCOMPARE(bounded.uploads(), 1);
        bounded.setTransferFunction(angioTf());
        bounded.render(camera, Width, Height, s);
        QCOMPARE(bounded.uploads(), 1);
        QCOMPARE(bounded.readFrame(), expected);

        {
            auto other = std::make_unique<OffscreenGl>();
            direct.render(camera, Width, Height, s);
            QCOMPARE(direct.uploads(), 2); // streamed again from the volume
            QCOMPARE(direct.readFrame(), expected);
        }
        m_gl->makeCurrent();
    }

    // The shader is built from the features a scene uses: an unshaded,
    // post-classified frame runs a variant without the shading and
    // pre-integration code, and each variant is built once.
    void eachFeatureSetRunsItsOwnVariant() {
        GlRayCaster gl;
        QCOMPARE(gl.programCount(), 1); // the plain variant, built up front
        gl.uploadVolume(*m_tiny);
        const MinMaxBlocks blocks(*m_tiny);
        const PreparedTransferFunction prepared(angioTf(), *m_tiny, blocks);
        const Camera camera = viewOf(*m_tiny, 30, 20, false);
        RayCastSettings s = settingsFor(*m_tiny);
        auto run = [&](Classification c, bool lit, bool gradientOpacity) {
            s.classification = c;
            s.shading.enabled = lit;
            s.shading.gradientOpacity.clear();
            if (gradientOpacity)
                s.shading.gradientOpacity = {{0, 0.2}, {100, 1}};
            gl.uploadClassification(prepared, s.sampleDistance / s.opacityUnitDistance, c);
            gl.render(camera, Width, Height, s);
            return gl.lastFeatures();
        };
        const auto plain = run(Classification::Post, false, false);
        QCOMPARE(plain.bits(), 0u);
        QCOMPARE(gl.programCount(), 1);
        const auto lit = run(Classification::Post, true, false);
        QVERIFY(lit.gradient && lit.lit && !lit.gradientOpacity && !lit.preintegrated);
        const auto edges = run(Classification::Post, false, true);
        QVERIFY(edges.gradient && !edges.lit && edges.gradientOpacity);
        const auto pre = run(Classification::Preintegrated, false, false);
        QVERIFY(pre.preintegrated && !pre.gradient);
        QCOMPARE(gl.programCount(), 4);
        const QImage again = (run(Classification::Post, false, false), gl.readFrame());
        QCOMPARE(gl.programCount(), 4); // reused, not rebuilt
        QVERIFY(test::matches(again, cpuFrame(*m_tiny, angioTf(), camera, s), MinPsnr, "gl-variant-plain"));
    }

    void aShaderThatDoesNotCompileReportsItsLog() {
        try {
            GlRayCaster broken("#version 330 core\nout vec4 c;\nvoid main() { c = undefinedThing; }\n");
            QFAIL("a broken shader compiled");
        } catch (const GlError& e) {
            const QString message = QString::fromUtf8(e.what());
            QVERIFY2(message.contains("does not compile") && message.contains("undefinedThing"),
                     qPrintable(message));
        }
    }

    void budgetComesFromOverrideDriverOrSettings() {
        GlLimits limits;
        QCOMPARE(contextBudgetBytes(int64_t(256) << 20, limits, 1024), int64_t(256) << 20);
        QCOMPARE(contextBudgetBytes(std::nullopt, limits, int64_t(1024) << 20), int64_t(1024) << 20);
        limits.driverFreeBytes = int64_t(8) << 30;
        QCOMPARE(contextBudgetBytes(std::nullopt, limits, 1), int64_t(6) << 30);
        QCOMPARE(contextBudgetBytes(int64_t(512) << 20, limits, 1), int64_t(512) << 20);
    }
};

QTEST_MAIN(TestGlRayCaster)
#include "tst_glraycaster.moc"
