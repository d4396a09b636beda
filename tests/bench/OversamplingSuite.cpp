#include "OversamplingSuite.h"

#include "BenchCommon.h"
#include "CpuRayCaster.h"
#include "CpuSceneRenderer.h"
#include "Scene.h"
#include "VolumeLoader.h"

#include <QElapsedTimer>
#include <QFileInfo>

#include <cstdio>

namespace fovea::bench {
namespace {

struct Timed {
    std::vector<double> ms;
    std::vector<uint8_t> rgba;
};

Timed renderRect(const Volume& volume, const MinMaxBlocks& blocks, const PreparedTransferFunction& tf,
                 const Camera& camera, QSize size, PixelRect rect, const RayCastSettings& settings, int frames) {
    Timed t;
    for (int i = 0; i < frames; ++i) {
        t.rgba.assign(size_t(size.width()) * size_t(size.height()) * 4, 0);
        QElapsedTimer timer;
        timer.start();
        CpuRayCaster(volume, blocks).render(camera, size.width(), size.height(), rect, tf, settings, t.rgba.data(),
                                            int64_t(size.width()) * 4);
        t.ms.push_back(double(timer.nsecsElapsed()) / 1e6);
    }
    return t;
}

} // namespace

std::vector<BenchRow> runOversamplingSuite(const BenchOptions& options, QStringList& failures) {
    std::vector<BenchRow> rows;
    for (const QString& file : options.scenes) {
        const QString name = QFileInfo(file).completeBaseName();
        Scene scene = Scene::load(file);
        const std::shared_ptr<const Volume> volume = loadVolume(scene.volume).volume;
        const MinMaxBlocks blocks(*volume);
        const PreparedTransferFunction tf(scene.tf, *volume, blocks);
        for (QSize size : options.sizes) {
            scene.viewportWidth = size.width();
            scene.viewportHeight = size.height();
            const Camera camera = sceneCamera(scene, *volume);
            RayCastSettings settings = sceneSettings(scene, *volume);
            settings.threads = options.threads;
            const FloatImage ref = sceneReference(options, name, scene, *volume, blocks, camera, settings);
            const PixelRect roi = centredRoi(size.width(), size.height(), 0.1);
            for (int rays : {1, 4, 16, 64}) {
                settings.raysPerPixel = rays;
                const int frames = rays >= 16 ? std::max(1, options.frames / 2) : options.frames;
                for (const auto& [variant, rect] : {std::pair{QStringLiteral("roi-10%"), roi},
                                                    {QStringLiteral("whole-view"), PixelRect{0, 0, size.width(), size.height()}}}) {
                    const Timed t = renderRect(*volume, blocks, tf, camera, size, rect, settings, frames);
                    BenchRow r;
                    r.suite = "oversampling";
                    r.scene = name;
                    r.width = size.width();
                    r.height = size.height();
                    r.renderer = "fovea-cpu";
                    r.variant = variant;
                    r.raysPerPixel = rays;
                    r.threads = options.threads;
                    r.roiFraction = double(rect.area()) / (double(size.width()) * size.height());
                    setTimes(r, t.ms);
                    setErrors(r, t.rgba, size, ref, roi);
                    r.psnrVsVtk = std::nan("");
                    rows.push_back(r);
                    std::printf("oversampling %-8s %4dx%-4d %2d rays/pixel %-10s %8.1f ms  %5.1f dB in the ROI\n",
                                qPrintable(name), size.width(), size.height(), rays, qPrintable(variant), r.msMedian,
                                r.psnrRefRoi);
                    std::fflush(stdout);
                    if (!(r.msMedian > 0))
                        failures.append(QStringLiteral("oversampling %1: no valid frame").arg(name));
                }
            }
        }
    }
    return rows;
}

} // namespace fovea::bench
