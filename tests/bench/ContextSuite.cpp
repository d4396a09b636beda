#include "ContextSuite.h"

#include "BenchCommon.h"
#include "ContextBaselines.h"

#include "ContextPass.h"
#include "CpuRayCaster.h"
#include "CpuSceneRenderer.h"
#include "GlContext.h"

#include <QElapsedTimer>

#include <cstdio>
#include <functional>

namespace fovea::bench {
namespace {

constexpr int MaxBuildRuns = 3; // ITK's discrete Gaussian takes about 20 s on vhf

double msOf(const QElapsedTimer& t) { return double(t.nsecsElapsed()) / 1e6; }

struct Method {
    QString name;
    std::function<Volume(const Volume&, const ContextScale&)> build;
};

std::vector<uint8_t> cpuFrame(const Volume& context, const Scene& scene, const Camera& camera,
                              RayCastSettings settings, int threads) {
    const int w = scene.viewportWidth, h = scene.viewportHeight;
    const MinMaxBlocks blocks(context);
    const PreparedTransferFunction tf(scene.tf, context, blocks);
    settings.threads = threads;
    std::vector<uint8_t> rgba(size_t(w) * size_t(h) * 4, 0);
    CpuRayCaster(context, blocks).render(camera, w, h, {0, 0, w, h}, tf, settings, rgba.data(), int64_t(w) * 4);
    return rgba;
}

BenchRow contextRow(const BenchScene& s, const QString& renderer, double budgetMiB, const ContextScale& scale,
                    const std::vector<double>& ms) {
    BenchRow r;
    r.suite = "context";
    r.scene = s.name;
    r.width = s.scene.viewportWidth;
    r.height = s.scene.viewportHeight;
    r.renderer = renderer;
    r.variant = QStringLiteral("budget-%1").arg(budgetMiB);
    r.budgetMiB = budgetMiB;
    r.contextScale = scale.factor;
    setTimes(r, ms);
    return r;
}

// From voxels in memory to the first context frame, a fresh pass each time.
std::vector<double> passToFirstFrame(OffscreenGl& gl, const BenchScene& s, int64_t budget, int runs,
                                     ContextScale& scale) {
    gl.makeCurrent();
    const int maxTexture = queryGlLimits().maxTexture3D;
    const Camera camera = sceneCamera(s.scene, *s.volume);
    const RayCastSettings settings = sceneSettings(s.scene, *s.volume);
    std::vector<double> ms;
    for (int i = 0; i < runs; ++i) {
        QElapsedTimer t;
        t.start();
        ContextPass pass(s.volume);
        pass.build(budget, maxTexture);
        pass.setTransferFunction(s.scene.tf);
        pass.render(camera, s.scene.viewportWidth, s.scene.viewportHeight, settings);
        ms.push_back(msOf(t));
        scale = pass.scale();
    }
    return ms;
}

} // namespace

std::vector<BenchRow> runContextSuite(const BenchOptions& options, double budgetMiB, QStringList& failures) {
    std::vector<BenchRow> rows;
    OffscreenGl gl;
    const std::vector<Method> methods{
        {"itk-discrete-gaussian", itkDiscreteGaussianContext}, // first: the others are compared with it
        {"fovea-stream", [](const Volume& v, const ContextScale& s) { return makeContextVolume(v, s); }},
        {"itk-recursive-gaussian", itkRecursiveGaussianContext},
        {"itk-bin-shrink", itkBinShrinkContext},
    };
    for (const QString& file : options.scenes) {
        const BenchScene s = loadBenchScene(file);
        const int64_t budget = int64_t(budgetMiB * double(1 << 20));
        ContextScale scale;
        const std::vector<double> pass = passToFirstFrame(gl, s, budget, std::max(1, options.frames), scale);
        rows.push_back(contextRow(s, "fovea-pass-first-frame", budgetMiB, scale, pass));
        std::printf("context %-10s budget %g MiB s %.3f (%lld x %lld x %lld): build, upload and first frame %.0f ms\n",
                    qPrintable(s.name), budgetMiB, scale.factor, qlonglong(scale.dims.x), qlonglong(scale.dims.y),
                    qlonglong(scale.dims.z), rows.back().msMedian);
        std::fflush(stdout);
        if (scale.factor >= 1) {
            std::printf("context %-10s: s = 1, the volume itself is the context\n", qPrintable(s.name));
            continue;
        }

        const Camera camera = sceneCamera(s.scene, *s.volume);
        const RayCastSettings settings = sceneSettings(s.scene, *s.volume);
        const MinMaxBlocks blocks(*s.volume);
        const FloatImage ref = sceneReference(options, s.name, s.scene, *s.volume, blocks, camera, settings);
        const QSize size(s.scene.viewportWidth, s.scene.viewportHeight);
        std::vector<std::vector<uint8_t>> frames;
        for (const Method& m : methods) {
            std::vector<double> ms;
            Volume context;
            for (int i = 0; i < std::min(MaxBuildRuns, std::max(1, options.frames)); ++i) {
                context = Volume();
                QElapsedTimer t;
                t.start();
                context = m.build(*s.volume, scale);
                ms.push_back(msOf(t));
            }
            const std::vector<uint8_t> rgba = cpuFrame(context, s.scene, camera, settings, options.threads);
            frames.push_back(rgba);
            BenchRow r = contextRow(s, m.name, budgetMiB, scale, ms);
            setErrors(r, rgba, size, ref, {});
            // psnrVsVtk holds the PSNR against the frame from ITK's discrete
            // Gaussian, the pipeline Fovea had.
            r.psnrVsVtk = compareImages(rgba.data(), size.width() * 4, frames.front().data(), size.width() * 4,
                                        {0, 0, size.width(), size.height()})
                              .psnr;
            rows.push_back(r);
            std::printf("context %-10s %-24s %8.0f ms  %5.2f dB vs reference  %5.1f dB vs itk-discrete\n",
                        qPrintable(s.name), qPrintable(m.name), r.msMedian, r.psnrRef, r.psnrVsVtk);
            std::fflush(stdout);
            if (!(r.psnrRef > 0))
                failures.append(QStringLiteral("context %1 %2: no valid frame").arg(s.name, m.name));
        }
    }
    return rows;
}

} // namespace fovea::bench
