#include "JitterSuite.h"

#include "BenchCommon.h"
#include "ContextPass.h"
#include "CpuRayCaster.h"
#include "CpuSceneRenderer.h"
#include "GlContext.h"

#include <QDir>
#include <QElapsedTimer>
#include <cstdio>
#include <functional>

namespace fovea::bench {
namespace {

// One frame of a pass: its time in ms and its pixels.
using RenderFrame = std::function<double(const RayCastSettings&, std::vector<uint8_t>&)>;

struct Side {
    std::vector<double> ms;
    std::vector<uint8_t> rgba;
};

// Off and on frame for frame after a warm-up each, so drift hits both alike.
std::array<Side, 2> interleaveOffOn(int frames, const RayCastSettings& base,
                                    const RenderFrame& render) {
    std::array<Side, 2> sides;
    RayCastSettings s[2] = {base, base};
    s[0].rayJitter = false;
    s[1].rayJitter = true;
    for (int j = 0; j < 2; ++j)
        render(s[j], sides[size_t(j)].rgba);
    for (int i = 0; i < frames; ++i)
        for (int j = 0; j < 2; ++j)
            sides[size_t(j)].ms.push_back(render(s[j], sides[size_t(j)].rgba));
    return sides;
}

void addRows(const QString& scene, QSize size, const QString& renderer, int rays,
             const std::array<Side, 2>& sides, const FloatImage& ref, int threads,
             std::vector<BenchRow>& rows) {
    for (int j = 0; j < 2; ++j) {
        BenchRow r;
        r.suite = "jitter";
        r.scene = scene;
        r.width = size.width();
        r.height = size.height();
        r.renderer = renderer;
        r.variant = QStringLiteral("%1 %2").arg(rays == 1 ? QStringLiteral("1-ray")
                                                          : QStringLiteral("%1-rays").arg(rays),
                                                j ? QStringLiteral("on") : QStringLiteral("off"));
        r.raysPerPixel = rays;
        r.threads = threads;
        setTimes(r, sides[size_t(j)].ms);
        setErrors(r, sides[size_t(j)].rgba, size, ref, {});
        rows.push_back(r);
    }
    const BenchRow& off = rows[rows.size() - 2];
    const BenchRow& on = rows.back();
    std::printf("jitter %-10s %-9s %-7s %4dx%-4d off %7.1f ms %5.2f dB  on %7.1f ms %5.2f dB  "
                "(%+.2f dB, x%.2f)\n",
                qPrintable(scene), qPrintable(renderer), qPrintable(off.variant.section(' ', 0, 0)),
                off.width, off.height, off.msMedian, off.psnrRef, on.msMedian, on.psnrRef,
                on.psnrRef - off.psnrRef, on.msMedian / off.msMedian);
    std::fflush(stdout);
}

void savePair(const QString& outDir, const QString& scene, const QString& pass, QSize size,
              const std::array<Side, 2>& sides) {
    for (int j = 0; j < 2; ++j) {
        const QImage image(sides[size_t(j)].rgba.data(), size.width(), size.height(),
                           size.width() * 4, QImage::Format_RGBA8888);
        image.save(QDir(outDir).filePath(
            QStringLiteral("jitter-%1-%2-%3.png").arg(scene, pass, j ? "on" : "off")));
    }
}

} // namespace

std::vector<BenchRow> runJitterSuite(const BenchOptions& options, double budgetMiB,
                                     const QString& outDir, QStringList& failures) {
    std::vector<BenchRow> rows;
    OffscreenGl gl;
    for (const QString& file : options.scenes) {
        auto [name, scene, volume] = loadBenchScene(file);
        const MinMaxBlocks blocks(*volume);
        const PreparedTransferFunction tf(scene.tf, *volume, blocks);
        for (QSize size : options.sizes) {
            scene.viewportWidth = size.width();
            scene.viewportHeight = size.height();
            const Camera camera = sceneCamera(scene, *volume);
            RayCastSettings settings = sceneSettings(scene, *volume);
            settings.threads = options.threads;
            std::fprintf(stderr, "  %s reference (cached in %s)...\n", qPrintable(name),
                         qPrintable(options.cacheDir));
            const FloatImage ref =
                sceneReference(options, name, scene, *volume, blocks, camera, settings);
            const int w = size.width(), h = size.height();
            const RenderFrame cpu = [&](const RayCastSettings& s, std::vector<uint8_t>& rgba) {
                rgba.assign(size_t(w) * size_t(h) * 4, 0);
                QElapsedTimer t;
                t.start();
                CpuRayCaster(*volume, blocks)
                    .render(camera, w, h, {0, 0, w, h}, tf, s, rgba.data(), w * 4);
                return double(t.nsecsElapsed()) / 1e6;
            };
            for (int rays : {1, 4}) {
                RayCastSettings s = settings;
                s.raysPerPixel = rays;
                const auto sides = interleaveOffOn(options.frames, s, cpu);
                addRows(name, size, "fovea-cpu", rays, sides, ref, options.threads, rows);
                if (name == "steep" && rays == 1)
                    savePair(outDir, name, "cpu", size, sides);
            }
            gl.makeCurrent();
            {
                ContextPass pass(volume);
                pass.build(int64_t(budgetMiB * double(1 << 20)), queryGlLimits().maxTexture3D);
                pass.setTransferFunction(scene.tf);
                const RenderFrame gpu = [&](const RayCastSettings& s, std::vector<uint8_t>& rgba) {
                    const double ms = pass.render(camera, w, h, s);
                    rgba = bytesOf(pass.readFrame());
                    return ms;
                };
                RayCastSettings s = settings;
                s.raysPerPixel = 1;
                s.stepFactor = 1;
                const auto sides = interleaveOffOn(options.frames, s, gpu);
                addRows(name, size, "fovea-gpu", 1, sides, ref, options.threads, rows);
                rows[rows.size() - 1].contextScale = rows[rows.size() - 2].contextScale =
                    pass.scale().factor;
                if (name == "steep")
                    savePair(outDir, name, "gpu", size, sides);
            }
        }
    }
    flagInvalidFrames("jitter", rows, failures);
    return rows;
}

} // namespace fovea::bench
