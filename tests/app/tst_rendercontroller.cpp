// RenderController without a GL context, as the thread-safety suites run it
// (also under ThreadSanitizer, label tsan): CPU-mode frames on the render
// pool, requests that supersede frames in flight, and frames that match the
// headless renderer's bytes once the controller is idle.
#include "CpuSceneRenderer.h"
#include "Phantom.h"
#include "RenderController.h"

#include <QSignalSpy>
#include <QTest>

#include <cmath>

using namespace fovea;

class TestRenderController : public QObject {
    Q_OBJECT
    std::shared_ptr<const Volume> m_volume = std::make_shared<const Volume>(makePhantom(PhantomSize::Tiny));

    Scene cpuScene(RenderController& controller) const {
        Scene s;
        s.mode = RenderMode::Cpu;
        s.viewportWidth = 96;
        s.viewportHeight = 64;
        s.camera = controller.defaultCamera(s);
        return s;
    }

    static QImage lastFrameOnceIdle(RenderController& controller) {
        QImage last;
        QObject::connect(&controller, &RenderController::frameReady, &controller,
                         [&last](const QImage& frame, const FrameTimes&) { last = frame; });
        QSignalSpy idle(&controller, &RenderController::idle);
        if (!idle.wait(60000))
            qFatal("the controller never became idle");
        return last;
    }

  private slots:
    void aCpuFrameMatchesTheHeadlessRenderer() {
        RenderController controller;
        controller.setVolume(m_volume);
        const Scene scene = cpuScene(controller);
        controller.requestFrame(scene);
        const QImage shown = lastFrameOnceIdle(controller);
        CpuSceneRenderer headless(m_volume);
        QCOMPARE(shown.convertToFormat(QImage::Format_RGBA8888), headless.render(scene).image);
    }

    // A burst of camera moves, each superseding the last while its CPU job
    // runs: every job is cancelled or finished on the pool, nothing races,
    // and the view ends on the last request's picture.
    void requestsSupersedeFramesInFlight() {
        RenderController controller;
        controller.setVolume(m_volume);
        Scene scene = cpuScene(controller);
        QImage last;
        connect(&controller, &RenderController::frameReady, this,
                [&last](const QImage& frame, const FrameTimes&) { last = frame; });
        QSignalSpy errors(&controller, &RenderController::renderError);
        for (int i = 0; i < 12; ++i) {
            azimuth(*scene.camera, 7.0);
            controller.requestFrame(scene);
            QTest::qWait(i % 3); // some land mid-frame, some between frames
        }
        QSignalSpy idle(&controller, &RenderController::idle);
        QVERIFY(controller.isBusy() ? idle.wait(60000) : true);
        QVERIFY(errors.isEmpty());
        CpuSceneRenderer headless(m_volume);
        QCOMPARE(last.convertToFormat(QImage::Format_RGBA8888), headless.render(scene).image);
    }

    // A CPU job that throws (here: a NaN camera, refused at the caster's
    // door) reaches renderError on the GUI thread; no frame of it is shown,
    // and the controller goes idle and takes the next request.
    void aFailingCpuJobReportsAndRecovers() {
        RenderController controller;
        controller.setVolume(m_volume);
        Scene scene = cpuScene(controller);
        Scene broken = scene;
        broken.camera->position.x = std::nan("");
        QSignalSpy errors(&controller, &RenderController::renderError);
        QSignalSpy frames(&controller, &RenderController::frameReady);
        controller.requestFrame(broken);
        QVERIFY(errors.wait(60000));
        QVERIFY2(errors.first().first().toString().contains("non-finite"),
                 qPrintable(errors.first().first().toString()));
        QTRY_VERIFY_WITH_TIMEOUT(!controller.isBusy(), 60000);
        QCOMPARE(frames.count(), 0);
        controller.requestFrame(scene);
        const QImage shown = lastFrameOnceIdle(controller);
        QCOMPARE(shown.convertToFormat(QImage::Format_RGBA8888), CpuSceneRenderer(m_volume).render(scene).image);
    }

    // Hybrid frames without a GL context: the ROI on the pool, then
    // refinement tiles one pool job after another while ROI moves and camera
    // moves supersede them; the view ends on the CPU-only frame of the last
    // request. Under ThreadSanitizer this drives every PoolHandOff hand-off.
    void refinementUnderSupersedingRequestsEndsOnTheCpuFrame() {
        RenderController controller;
        controller.setVolume(m_volume);
        Scene scene = cpuScene(controller);
        scene.mode = RenderMode::Hybrid;
        scene.roi = PixelRect{20, 10, 40, 30};
        controller.setProgressiveRefinement(true);
        QImage last;
        connect(&controller, &RenderController::frameReady, this,
                [&last](const QImage& frame, const FrameTimes&) { last = frame; });
        for (int i = 0; i < 10; ++i) {
            if (i % 2)
                azimuth(*scene.camera, 5.0);
            else
                scene.roi->x += 4;
            controller.requestFrame(scene);
            QTest::qWait(i % 4);
        }
        QSignalSpy idle(&controller, &RenderController::idle);
        QVERIFY(controller.isBusy() ? idle.wait(60000) : true);
        QVERIFY(controller.refinementTilesRendered() > 0);
        Scene cpu = scene;
        cpu.mode = RenderMode::Cpu;
        QCOMPARE(last.convertToFormat(QImage::Format_RGBA8888), CpuSceneRenderer(m_volume).render(cpu).image);
    }
};

QTEST_MAIN(TestRenderController)
#include "tst_rendercontroller.moc"
