#pragma once

// What the GUI suites that drive the real MainWindow share: the CPU render a
// scene's full-resolution pixels must equal, region comparison, and waiting
// until the workstation's frame is complete.

#include "CpuSceneRenderer.h"
#include "MainWindow.h"
#include "VolumeLoader.h"

#include <QImage>
#include <QSettings>
#include <QSignalSpy>
#include <QTest>

#include <memory>

namespace fovea::test {

constexpr int WorkstationTimeout = 120000; // ms; generous for a loaded 2-core machine

// The scene rendered by the CPU pass over the whole view with `tf` and
// `raysPerPixel` (the full-resolution pixels the ROI must show).
inline QImage cpuFrame(Scene scene, const TransferFunction& tf, int raysPerPixel = 1) {
    scene.mode = RenderMode::Cpu;
    scene.tf = tf;
    scene.raysPerPixel = raysPerPixel;
    scene.stepFactor = 1;
    return CpuSceneRenderer(loadVolume(scene.volume).volume).render(scene).image;
}
inline QImage cpuFrame(const Scene& scene) { return cpuFrame(scene, scene.tf); }

inline bool sameRegion(const QImage& a, const QImage& b, PixelRect r) {
    for (int y = r.y; y < r.y + r.height; ++y)
        for (int x = r.x; x < r.x + r.width; ++x)
            if (a.pixel(x, y) != b.pixel(x, y))
                return false;
    return true;
}

// Shows a MainWindow of `size` on phantom:tiny and waits until its context
// volume is built and its first frame complete.
// The workstation's progressive refinement for the windows made from now
// on. Suites that compare frames with the context pass turn it off.
inline void setProgressiveRefinement(bool on) { QSettings().setValue("render/progressiveRefinement", on); }

inline std::unique_ptr<MainWindow> openTinyPhantom(QSize size, bool refine = false) {
    setProgressiveRefinement(refine);
    auto window = std::make_unique<MainWindow>();
    window->resize(size);
    window->show();
    if (!QTest::qWaitForWindowExposed(window.get()))
        return nullptr;
    QSignalSpy loaded(window.get(), &MainWindow::volumeLoaded);
    window->openVolume("phantom:tiny");
    if (!loaded.wait(WorkstationTimeout) ||
        !QTest::qWaitFor([&] { return window->controller()->contextScale().has_value(); }, WorkstationTimeout))
        return nullptr;
    return window;
}

// True once no pass is running or waiting (the last frame is complete).
inline bool waitIdle(MainWindow& window) {
    QSignalSpy idle(&window, &MainWindow::renderIdle);
    QTest::qWait(50);
    if (!window.controller()->isBusy())
        return true;
    return idle.wait(WorkstationTimeout) || !window.controller()->isBusy();
}

} // namespace fovea::test
