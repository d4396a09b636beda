#include "FrameSuite.h"

#include "BenchCommon.h"

#include "CpuSceneRenderer.h"
#include "GlContext.h"
#include "HeadlessRenderer.h"
#include "MainWindow.h"
#include "RenderController.h"
#include "Scene.h"
#include "VolumeLoader.h"
#include "VolumeView.h"

#include <QApplication>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QFile>
#include <QFileInfo>
#include <QMouseEvent>
#include <QSettings>
#include <QTest>
#include <QTextStream>
#include <QTimer>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fovea::bench {
namespace {

constexpr int WaitMs = 600000;

bool waitFor(RenderController& controller) {
    if (!controller.isBusy())
        return true;
    QEventLoop loop;
    QTimer::singleShot(WaitMs, &loop, &QEventLoop::quit);
    QObject::connect(&controller, &RenderController::idle, &loop, &QEventLoop::quit);
    loop.exec();
    return !controller.isBusy();
}

struct Curve {
    QString name;
    std::vector<std::pair<double, double>> points; // ms, refined fraction
};

// (1) Serial vs concurrent camera-moved frames.
void serialAgainstConcurrent(const QString& name, Scene scene, const std::shared_ptr<const Volume>& volume,
                             const BenchOptions& options, double budgetMiB, const std::vector<double>& fractions,
                             std::vector<BenchRow>& rows, QStringList& failures) {
    const GlLimits limits = queryGlLimits();
    HeadlessRenderer renderer(volume, limits, budgetMiB);
    const MinMaxBlocks blocks(*volume);
    for (QSize size : options.sizes) {
        scene.viewportWidth = size.width();
        scene.viewportHeight = size.height();
        scene.camera = sceneCamera(scene, *volume);
        RayCastSettings settings = sceneSettings(scene, *volume);
        const FloatImage ref = sceneReference(options, name, scene, *volume, blocks, *scene.camera, settings);
        for (double fraction : fractions) {
            scene.roi = centredRoi(size.width(), size.height(), fraction);
            renderer.prepare(scene);
            std::vector<double> serial, concurrent, overlap;
            QImage serialFrame, concurrentFrame;
            for (int i = 0; i < options.frames; ++i) {
                HeadlessTimes t;
                serialFrame = renderer.render(scene, false, &t);
                serial.push_back(t.total);
                concurrentFrame = renderer.render(scene, true, &t);
                concurrent.push_back(t.total);
                overlap.push_back(std::isfinite(t.overlap) ? t.overlap : 0.0);
            }
            if (serialFrame != concurrentFrame)
                failures.append(QStringLiteral("frame %1: serial and concurrent frames differ").arg(name));
            for (auto [label, ms, frame] : {std::tuple{"fovea-hybrid-serial", &serial, &serialFrame},
                                            std::tuple{"fovea-hybrid-concurrent", &concurrent, &concurrentFrame}}) {
                BenchRow r;
                r.suite = "frame";
                r.scene = name;
                r.renderer = label;
                r.variant = "camera-moved";
                r.width = size.width();
                r.height = size.height();
                r.threads = options.threads;
                r.budgetMiB = budgetMiB;
                r.roiFraction = fraction;
                r.contextScale = renderer.contextPass() ? renderer.contextPass()->scale().factor : 1.0;
                setTimes(r, *ms);
                setErrors(r, bytesOf(*frame), size, ref, *scene.roi);
                rows.push_back(r);
            }
            std::printf("frame %-10s %4dx%-4d roi %5.1f %%: serial %7.1f ms, concurrent %7.1f ms (overlap %6.1f ms), "
                        "%5.1f dB, identical %s\n",
                        qPrintable(name), size.width(), size.height(), fraction * 100, median(serial),
                        median(concurrent), median(overlap), rows.back().psnrRef,
                        serialFrame == concurrentFrame ? "yes" : "NO");
            std::fflush(stdout);
        }
    }
}

// (2) A camera move, then refinement until the whole view is full resolution.
void timeToFullResolution(const QString& name, Scene scene, const std::shared_ptr<const Volume>& volume,
                          const BenchOptions& options, double budgetMiB, std::vector<BenchRow>& rows,
                          std::vector<Curve>& curves, QStringList& failures) {
    OffscreenGlRunner runner; // the workstation's own kind of context
    const MinMaxBlocks blocks(*volume);
    for (QSize size : options.sizes) {
        RenderController controller;
        controller.setGlRunner(&runner);
        controller.setVolume(volume);
        scene.viewportWidth = size.width();
        scene.viewportHeight = size.height();
        scene.camera = sceneCamera(scene, *volume);
        scene.roi = centredRoi(size.width(), size.height(), 0.1);
        scene.vramBudgetMiB = budgetMiB;
        controller.requestFrame(scene);
        if (!QTest::qWaitFor([&] { return controller.contextScale().has_value(); }, WaitMs) || !waitFor(controller)) {
            failures.append(QStringLiteral("frame %1: no context volume").arg(name));
            continue;
        }
        Curve curve{QStringLiteral("%1 %2x%3").arg(name).arg(size.width()).arg(size.height()), {}};
        QImage last;
        QElapsedTimer clock;
        const double viewPixels = double(size.width()) * size.height();
        QObject::connect(&controller, &RenderController::frameReady, &controller,
                         [&](const QImage& frame, const FrameTimes&) {
                             last = frame;
                             curve.points.emplace_back(double(clock.nsecsElapsed()) / 1e6,
                                                       double(controller.cache().heldPixels()) / viewPixels);
                         });
        azimuth(*scene.camera, 5); // camera moved: nothing is full resolution but the new ROI
        controller.setProgressiveRefinement(true);
        clock.start();
        controller.requestFrame(scene);
        if (!waitFor(controller) || !controller.cache().heldPixels()) {
            failures.append("frame " + curve.name + ": refinement did not finish");
            continue;
        }
        const double ms = double(clock.nsecsElapsed()) / 1e6;
        const RayCastSettings settings = sceneSettings(scene, *volume);
        const FloatImage ref = sceneReference(options, name, scene, *volume, blocks, *scene.camera, settings);
        BenchRow r;
        r.suite = "frame";
        r.scene = name;
        r.renderer = "fovea-refinement";
        r.variant = "time-to-full-resolution";
        r.width = size.width();
        r.height = size.height();
        r.threads = options.threads;
        r.budgetMiB = budgetMiB;
        r.roiFraction = 1;
        setTimes(r, {ms});
        setErrors(r, bytesOf(last), size, ref, {});
        rows.push_back(r);
        Scene cpu = scene;
        cpu.mode = RenderMode::Cpu;
        const bool identical = last.convertToFormat(QImage::Format_RGBA8888) == CpuSceneRenderer(volume).render(cpu).image;
        if (!identical)
            failures.append("frame " + curve.name + ": the refined view is not the CPU-only frame");
        std::printf("frame %-10s %4dx%-4d: whole view full resolution after %8.1f ms (%d tiles, %5.1f dB, "
                    "CPU-only frame %s)\n",
                    qPrintable(name), size.width(), size.height(), ms, controller.refinementTilesRendered(), r.psnrRef,
                    identical ? "identical" : "DIFFERS");
        std::fflush(stdout);
        curves.push_back(std::move(curve));
    }
}

void send(QWidget* w, QEvent::Type type, QPointF pos, Qt::MouseButtons buttons) {
    QMouseEvent e(type, pos, w->mapToGlobal(pos), Qt::LeftButton, buttons, Qt::NoModifier);
    QApplication::sendEvent(w, &e);
}

struct Gaps {
    double maxMs = 0, p95Ms = 0, medianMs = 0;
    double contextMs = 0; // median GL pass of the drag's frames
    int frames = 0;
};

// (3) A rotate drag of `seconds` in the real window, one mouse move every
// 16 ms, while a 5 ms timer notes the gaps between its events.
Gaps dragGaps(MainWindow& window, bool concurrent, double bandMs, double seconds) {
    window.controller()->setConcurrentPasses(concurrent);
    window.controller()->setContextBandTargetMs(bandMs);
    QWidget* view = window.view();
    std::vector<double> gaps;
    QElapsedTimer sinceTick;
    QTimer ticker;
    ticker.setTimerType(Qt::PreciseTimer);
    ticker.setInterval(5);
    QObject::connect(&ticker, &QTimer::timeout, [&] {
        gaps.push_back(double(sinceTick.nsecsElapsed()) / 1e6);
        sinceTick.start();
    });
    int frames = 0;
    std::vector<double> contextMs;
    const auto counter = QObject::connect(window.controller(), &RenderController::frameReady,
                                          [&](const QImage&, const FrameTimes& t) {
                                              ++frames;
                                              if (std::isfinite(t.contextMs))
                                                  contextMs.push_back(t.contextMs);
                                          });
    const QPointF start(view->width() / 2.0, view->height() / 2.0);
    send(view, QEvent::MouseButtonPress, start, Qt::LeftButton);
    QElapsedTimer drag;
    drag.start();
    sinceTick.start();
    ticker.start();
    QTimer mover;
    mover.setInterval(16);
    int step = 0;
    QObject::connect(&mover, &QTimer::timeout, [&] {
        ++step;
        send(view, QEvent::MouseMove, start + QPointF(40 * std::sin(step * 0.05), 3 * std::sin(step * 0.11)),
             Qt::LeftButton);
    });
    mover.start();
    while (drag.elapsed() < qint64(seconds * 1000))
        QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
    mover.stop();
    ticker.stop();
    send(view, QEvent::MouseButtonRelease, start, Qt::NoButton);
    QObject::disconnect(counter);
    Gaps g;
    g.frames = frames;
    g.contextMs = median(contextMs);
    if (!gaps.empty()) {
        std::sort(gaps.begin(), gaps.end());
        g.maxMs = gaps.back();
        g.p95Ms = gaps[size_t(0.95 * double(gaps.size() - 1))];
        g.medianMs = median(gaps);
    }
    return g;
}

struct DragSetting {
    QString name;
    bool concurrent;
    double bandMs;
};
const DragSetting DragSettings[] = {{"serial", false, 0},
                                    {"concurrent, one draw", true, 0},
                                    {"concurrent, banded", true, ContextPassDriver::DefaultBandTargetMs}};

void writeGaps(const QString& path, const std::vector<std::tuple<QString, QString, Gaps>>& all) {
    QFile f(path);
    if (!f.open(QIODevice::WriteOnly | QIODevice::Truncate))
        return;
    QTextStream out(&f);
    out << "scene,passes,max_gap_ms,p95_gap_ms,median_gap_ms,frames,context_ms_median\n";
    for (const auto& [scene, setting, g] : all)
        out << scene << ',' << setting << ',' << g.maxMs << ',' << g.p95Ms << ','
            << g.medianMs << ',' << g.frames << ',' << g.contextMs << '\n';
}

void writeCurves(const QString& path, const std::vector<Curve>& curves) {
    QFile f(path);
    if (!f.open(QIODevice::WriteOnly | QIODevice::Truncate))
        return;
    QTextStream out(&f);
    out << "view,ms,refined_fraction\n";
    for (const Curve& c : curves)
        for (auto [ms, fraction] : c.points)
            out << c.name << ',' << ms << ',' << fraction << '\n';
}

} // namespace

std::vector<BenchRow> runFrameSuite(const BenchOptions& options, double budgetMiB,
                                    const std::vector<double>& roiFractions, const QString& outDir,
                                    double dragSeconds, bool dragOnly, QStringList& failures) {
    std::vector<BenchRow> rows;
    std::vector<Curve> curves;
    std::vector<std::tuple<QString, QString, Gaps>> gaps;
    if (!dragOnly) {
        OffscreenGl gl;
        for (const QString& file : options.scenes) {
            const auto [name, scene, volume] = loadBenchScene(file);
            serialAgainstConcurrent(name, scene, volume, options, budgetMiB, roiFractions, rows, failures);
            timeToFullResolution(name, scene, volume, options, budgetMiB, rows, curves, failures);
            gl.makeCurrent();
        }
    }
    // The drag in the workstation, on the first scene at the largest size.
    QSettings().setValue("render/progressiveRefinement", false);
    Scene first = Scene::load(options.scenes.front());
    first.vramBudgetMiB = budgetMiB;
    QSize largest = options.sizes.front();
    for (QSize s : options.sizes)
        largest = s.width() > largest.width() ? s : largest;
    MainWindow window;
    window.resize(largest + QSize(440, 160)); // the docks take about that much
    window.show();
    if (!QTest::qWaitForWindowExposed(&window)) {
        failures.append("frame: the workstation window did not show");
        return rows;
    }
    window.openVolume(first.volume);
    if (!QTest::qWaitFor([&] { return window.controller()->contextScale().has_value(); }, WaitMs)) {
        failures.append("frame: the workstation built no context volume");
        return rows;
    }
    window.setScene(first); // its camera and TF, at the view's size
    if (!QTest::qWaitFor([&] { return !window.controller()->isBusy(); }, WaitMs))
        failures.append("frame: the workstation did not finish its first frame");
    const QString name = QFileInfo(options.scenes.front()).completeBaseName();
    const QSize view = window.view()->pixelSize();
    std::printf("frame %-10s drag in a %dx%d view, %s budget %g MiB\n", qPrintable(name), view.width(), view.height(),
                qPrintable(first.volume), budgetMiB);
    dragGaps(window, true, 0, 1.0); // warm-up: first uploads and shader compiles are not the drag's
    for (int round = 0; round < 2; ++round)
        for (const DragSetting& setting : DragSettings) {
        const Gaps g = dragGaps(window, setting.concurrent, setting.bandMs, dragSeconds);
        gaps.emplace_back(name, setting.name, g);
        std::printf("frame %-10s drag %.1f s, %s: longest event-loop gap %6.1f ms (p95 %5.1f, median %4.1f), "
                    "%d frames, GL pass %.1f ms\n",
                    qPrintable(name), dragSeconds, qPrintable(setting.name.leftJustified(20)), g.maxMs, g.p95Ms,
                    g.medianMs, g.frames, g.contextMs);
        std::fflush(stdout);
    }
    window.controller()->setConcurrentPasses(true);
    window.controller()->setContextBandTargetMs(ContextPassDriver::DefaultBandTargetMs);
    if (dragOnly) {
        writeGaps(QDir(outDir).filePath("drag-gaps.csv"), gaps);
        return rows;
    }
    writeCurves(QDir(outDir).filePath("refinement.csv"), curves);
    writeGaps(QDir(outDir).filePath("drag-gaps.csv"), gaps);
    for (const BenchRow& r : rows)
        if (!(r.msMedian > 0))
            failures.append(QStringLiteral("frame %1 %2: no valid frame").arg(r.scene, r.renderer));
    return rows;
}

} // namespace fovea::bench
