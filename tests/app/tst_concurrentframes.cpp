// RenderController with a real GL context (offscreen, under Xvfb): the CPU
// job of a hybrid frame starts before its GL pass completes and the GL pass
// completes while the CPU job still runs (instrumented with the job-start
// hook, not timed; the serial baseline shows the instrument tells them
// apart), a pass issued in bands equals the one-draw pass, and a camera
// move stops progressive refinement before another tile of the old view
// starts.
#include "CpuSceneRenderer.h"
#include "Phantom.h"
#include "RenderController.h"

#include <QSignalSpy>
#include <QTest>

#include <atomic>
#include <chrono>
#include <thread>

using namespace fovea;

namespace {

constexpr int Timeout = 120000;

} // namespace

class TestConcurrentFrames : public QObject {
    Q_OBJECT
    std::shared_ptr<const Volume> m_volume = std::make_shared<const Volume>(makePhantom(PhantomSize::Tiny));

    Scene hybridScene(const RenderController& controller) const {
        Scene s;
        s.mode = RenderMode::Hybrid;
        s.viewportWidth = 320;
        s.viewportHeight = 200;
        s.roi = PixelRect{110, 60, 100, 80};
        s.vramBudgetMiB = 0.2;
        s.camera = controller.defaultCamera(s);
        return s;
    }

    static bool waitIdle(RenderController& controller) {
        QSignalSpy idle(&controller, &RenderController::idle);
        return !controller.isBusy() || idle.wait(Timeout) || !controller.isBusy();
    }

    // A controller whose context volume is built and whose first frame is done.
    void ready(RenderController& controller, OffscreenGlRunner& gl, Scene& scene) {
        controller.setGlRunner(&gl);
        controller.setVolume(m_volume);
        scene = hybridScene(controller);
        QSignalSpy built(&controller, &RenderController::contextReady);
        controller.requestFrame(scene);
        QVERIFY(built.wait(Timeout));
        QVERIFY(waitIdle(controller));
    }

  private slots:
    void theCpuJobStartsBeforeTheContextPassCompletes_data() {
        QTest::addColumn<bool>("concurrent");
        QTest::newRow("concurrent") << true;
        QTest::newRow("serial baseline") << false;
    }
    void theCpuJobStartsBeforeTheContextPassCompletes() {
        QFETCH(bool, concurrent);
        OffscreenGlRunner gl;
        RenderController controller;
        Scene scene;
        ready(controller, gl, scene);
        controller.setConcurrentPasses(concurrent);
        std::atomic<bool> contextDone{false}, startedFirst{false}, contextEndedDuringJob{false};
        std::atomic<int> jobs{0};
        connect(&controller, &RenderController::contextPassFinished, this, [&] { contextDone = true; });
        // On the pool thread: note the order, then hold the job until the GL
        // pass reports (the event loop polls its fence meanwhile).
        controller.setCpuJobStartHook([&] {
            if (jobs++ > 0)
                return;
            startedFirst = !contextDone.load();
            for (int i = 0; i < 5000 && !contextDone.load(); ++i)
                std::this_thread::sleep_for(std::chrono::milliseconds(1));
            contextEndedDuringJob = contextDone.load() && startedFirst.load();
        });
        azimuth(*scene.camera, 10);
        QSignalSpy frames(&controller, &RenderController::frameReady);
        controller.requestFrame(scene);
        QVERIFY(waitIdle(controller));
        QCOMPARE(jobs.load(), 1);
        QCOMPARE(startedFirst.load(), concurrent);
        QCOMPARE(contextEndedDuringJob.load(), concurrent);
        QVERIFY(!frames.isEmpty());
        const FrameTimes times = frames.last().at(1).value<FrameTimes>();
        QVERIFY(std::isfinite(times.contextMs) && std::isfinite(times.roiMs) && std::isfinite(times.composeMs));
        QVERIFY(times.totalMs >= times.composeMs);
        if (concurrent)
            QVERIFY(times.overlapMs > 0);
        else
            QCOMPARE(times.overlapMs, 0.0);
    }

    // Refinement runs tile by tile; a rotate requested while a tile is in
    // flight cancels it, and no other tile of the old view starts before the
    // rotated frame shows.
    void aRotateStopsRefinementBeforeTheNextTile() {
        OffscreenGlRunner gl;
        RenderController controller;
        Scene scene;
        ready(controller, gl, scene);
        std::atomic<int> jobsStarted{0};
        controller.setCpuJobStartHook([&] { ++jobsStarted; });
        int startedAtRotate = -1, tilesAtRotate = -1;
        bool rotatedShown = false;
        Scene rotated = scene;
        azimuth(*rotated.camera, 15);
        connect(&controller, &RenderController::frameReady, this, [&](const QImage&, const FrameTimes& times) {
            if (startedAtRotate < 0 && times.refinement && controller.isBusy()) {
                // The next tile is in flight now: rotate.
                startedAtRotate = jobsStarted.load();
                tilesAtRotate = controller.refinementTilesRendered();
                controller.requestFrame(rotated);
            } else if (startedAtRotate >= 0 && !times.refinement && !rotatedShown) {
                rotatedShown = true;
                QCOMPARE(controller.refinementTilesRendered(), tilesAtRotate); // the tile in flight was dropped
                QCOMPARE(jobsStarted.load(), startedAtRotate + 1);             // only the rotated frame's ROI
                controller.setProgressiveRefinement(false);
            }
        });
        controller.setProgressiveRefinement(true);
        QTRY_VERIFY_WITH_TIMEOUT(rotatedShown, Timeout);
        QVERIFY(waitIdle(controller));
        QVERIFY(tilesAtRotate > 0);
    }

    // A pass issued in bands of rows (scissored, two in flight) gives the
    // same context image as one draw, the last band a partial one.
    void aBandedContextPassIsTheOneDrawPass() {
        OffscreenGlRunner gl;
        RenderController controller;
        Scene scene;
        ready(controller, gl, scene);
        controller.setContextBandTargetMs(0);
        const QImage oneDraw = controller.contextImage();
        QVERIFY(!oneDraw.isNull());
        Scene other = scene;
        dolly(*other.camera, 1.6); // another picture in every row of the frame texture
        QSignalSpy passes(&controller, &RenderController::contextPassFinished);
        controller.requestFrame(other);
        QVERIFY(waitIdle(controller));
        controller.setContextBandTargetMs(1e-3); // every pass takes longer: the most bands
        controller.requestFrame(scene); // the first camera again, now in bands of 64 rows
        QVERIFY(waitIdle(controller));
        QCOMPARE(passes.count(), 2);
        QCOMPARE(controller.contextImage(), oneDraw);
    }

    // With the camera still, refinement ends on the CPU-only frame, bit for bit.
    void refinementEndsOnTheCpuOnlyFrame() {
        OffscreenGlRunner gl;
        RenderController controller;
        Scene scene;
        ready(controller, gl, scene);
        QImage last;
        connect(&controller, &RenderController::frameReady, this,
                [&last](const QImage& frame, const FrameTimes&) { last = frame; });
        controller.setProgressiveRefinement(true);
        QVERIFY(waitIdle(controller));
        Scene cpu = scene;
        cpu.mode = RenderMode::Cpu;
        QCOMPARE(last, CpuSceneRenderer(m_volume).render(cpu).image);
        QVERIFY(controller.refinementTilesRendered() >= (320 / 64) * (200 / 64));
    }
};

QTEST_MAIN(TestConcurrentFrames)
#include "tst_concurrentframes.moc"
