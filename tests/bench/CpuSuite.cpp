#include "CpuSuite.h"

#include "BenchCommon.h"

#include "CpuRayCaster.h"
#include "CpuSceneRenderer.h"
#include "ReferenceRenderer.h"
#include "Scene.h"
#include "VolumeLoader.h"
#include "VtkBaseline.h"

#include <QElapsedTimer>
#include <QFileInfo>
#include <QSize>

#include <cmath>
#include <cstdio>
#include <ctime>

namespace fovea::bench {
namespace {

double processCpuMs() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) / 1e6;
}

struct Timed {
    std::vector<double> ms, cpuMs;
    std::vector<uint8_t> rgba;
    int64_t samples = 0;
};

class SceneBench {
  public:
    SceneBench(const Scene& scene, const LoadedVolume& loaded, const BenchOptions& options)
        : m_scene(scene), m_volume(*loaded.volume), m_blocks(m_volume),
          m_tf(scene.tf, m_volume, m_blocks), m_options(options) {}

    Camera camera() const { return sceneCamera(m_scene, m_volume); }

    RayCastSettings settings(int rpp = 1, int stepFactor = 1) const {
        RayCastSettings s = sceneSettings(m_scene, m_volume);
        s.threads = m_options.threads;
        s.raysPerPixel = rpp;
        s.stepFactor = stepFactor;
        return s;
    }

    void foveaFrame(const RayCastSettings& s, Timed& out) const {
        const int w = m_scene.viewportWidth, h = m_scene.viewportHeight;
        out.rgba.assign(size_t(w) * size_t(h) * 4, 0);
        QElapsedTimer t;
        const double cpu0 = processCpuMs();
        t.start();
        const RayCastStats stats = CpuRayCaster(m_volume, m_blocks)
                                       .render(camera(), w, h, {0, 0, w, h}, m_tf, s, out.rgba.data(), w * 4);
        out.ms.push_back(double(t.nsecsElapsed()) / 1e6);
        out.cpuMs.push_back(processCpuMs() - cpu0);
        out.samples = stats.samples;
    }

    // The scene's reference, or one traced with `rays` per pixel instead.
    FloatImage reference(const QString& sceneName, int rays = 0) const {
        std::fprintf(stderr, "  reference (cached in %s)...\n", qPrintable(m_options.cacheDir));
        BenchOptions options = m_options;
        if (rays > 0)
            options.referenceRays = rays;
        return sceneReference(options, sceneName, m_scene, m_volume, m_blocks, camera(), settings());
    }

    const Volume& volume() const { return m_volume; }
    Scene& scene() { return m_scene; }

  private:
    Scene m_scene;
    const Volume& m_volume;
    MinMaxBlocks m_blocks;
    PreparedTransferFunction m_tf;
    const BenchOptions& m_options;
};

BenchRow makeRow(const QString& scene, QSize size, const QString& renderer, const QString& variant,
                 const Timed& t, const FloatImage& ref, const std::vector<uint8_t>* vtk, int threads,
                 int rpp = 1, int stepFactor = 1) {
    BenchRow r;
    r.suite = "cpu";
    r.scene = scene;
    r.width = size.width();
    r.height = size.height();
    r.renderer = renderer;
    r.variant = variant;
    r.raysPerPixel = rpp;
    r.stepFactor = stepFactor;
    r.threads = threads;
    setTimes(r, t.ms);
    r.cpuMsMedian = median(t.cpuMs);
    r.msamplesPerSecondPerCore = t.samples > 0 ? double(t.samples) / (r.msMedian / 1000.0) / 1e6 / threads : 0;
    setErrors(r, t.rgba, size, ref, centredRoi(size.width(), size.height(), 0.2));
    const PixelRect whole{0, 0, size.width(), size.height()};
    r.psnrVsVtk = vtk ? compareImages(t.rgba.data(), size.width() * 4, vtk->data(), size.width() * 4, whole).psnr
                      : std::nan("");
    return r;
}

} // namespace

std::vector<BenchRow> runCpuSuite(const BenchOptions& options, QStringList& failures) {
    std::vector<BenchRow> rows;
    for (const QString& file : options.scenes) {
        const QString name = QFileInfo(file).completeBaseName();
        const Scene base = Scene::load(file);
        std::fprintf(stderr, "scene %s: loading %s\n", qPrintable(name), qPrintable(base.volume));
        const LoadedVolume loaded = loadVolume(base.volume);
        SceneBench bench(base, loaded, options);
        VtkBaseline vtk(bench.volume(), VtkBaseline::Mapper::FixedPoint, options.threads);
        for (QSize size : options.sizes) {
            bench.scene().viewportWidth = size.width();
            bench.scene().viewportHeight = size.height();
            std::fprintf(stderr, " %dx%d\n", size.width(), size.height());
            const FloatImage ref = bench.reference(name);
            vtk.setScene(bench.camera(), size.width(), size.height(), bench.scene().tf,
                         bench.settings().sampleDistance, bench.settings().opacityUnitDistance,
                         bench.scene().background);
            // Each optimisation switched off on its own, to show what it buys.
            struct Variant {
                const char* name;
                RayCastSettings settings;
                Timed frames;
            };
            const RayCastSettings full = bench.settings();
            auto without = [&](auto change) {
                RayCastSettings s = full;
                change(s);
                return s;
            };
            std::vector<Variant> variants{
                {"skipping", full, {}},
                {"no-skipping", without([](RayCastSettings& s) { s.emptySpaceSkipping = false; }), {}},
                {"scalar-kernel", without([](RayCastSettings& s) { s.kernel = MarchKernel::Scalar; }), {}},
                {"single-rows", without([](RayCastSettings& s) { s.rowsPerBand = 1; }), {}},
                {"bands-8", without([](RayCastSettings& s) { s.rowsPerBand = 8; }), {}},
            };
            Timed vtkFrames;
            // Warm-up frame for each, then interleaved pairs against drift.
            bench.foveaFrame(full, variants.front().frames);
            vtk.render();
            variants.front().frames.ms.clear();
            variants.front().frames.cpuMs.clear();
            for (int i = 0; i < options.frames; ++i)
                for (size_t v = 0; v < variants.size(); ++v) {
                    bench.foveaFrame(variants[v].settings, variants[v].frames);
                    if (v == 0) {
                        const double cpu0 = processCpuMs();
                        vtkFrames.ms.push_back(vtk.render());
                        vtkFrames.cpuMs.push_back(processCpuMs() - cpu0);
                    }
                }
            vtkFrames.rgba = vtk.rgba();
            std::vector<BenchRow> measured;
            for (const Variant& v : variants)
                measured.push_back(makeRow(name, size, "fovea-cpu", v.name, v.frames, ref, &vtkFrames.rgba, options.threads));
            measured.push_back(makeRow(name, size, "vtk-fixed-point", "default", vtkFrames, ref, &vtkFrames.rgba, options.threads));
            rows.insert(rows.end(), measured.begin(), measured.end());
            auto msOf = [&](const char* variant) {
                for (const BenchRow& r : measured)
                    if (r.variant == QLatin1String(variant))
                        return r.msMedian;
                return std::nan("");
            };
            std::printf("  rows interleaved one by one (the paper): %.1f ms, in bands of 8: %.1f ms\n",
                        msOf("single-rows"), msOf("bands-8"));
            const BenchRow& f = measured.front();
            const BenchRow& v = measured.back();
            std::printf("cpu %-10s %4dx%-4d fovea %7.1f ms (cpu %7.1f, %5.1f dB, %5.1f Msamples/s/core)  vtk %7.1f ms "
                        "(cpu %7.1f, %5.1f dB)  speed-up %.2fx (cpu %.2fx)  fovea-vs-vtk %.1f dB  skipping buys %.2fx  "
                        "packets buy %.2fx\n",
                        qPrintable(name), size.width(), size.height(), f.msMedian, f.cpuMsMedian, f.psnrRef,
                        f.msamplesPerSecondPerCore, v.msMedian, v.cpuMsMedian, v.psnrRef, v.msMedian / f.msMedian,
                        v.cpuMsMedian / f.cpuMsMedian, f.psnrVsVtk, msOf("no-skipping") / f.msMedian,
                        msOf("scalar-kernel") / f.msMedian);
            std::fflush(stdout);
            if (!std::isfinite(f.msMedian) || f.msMedian <= 0 || !(f.psnrRef > 0))
                failures.append(QStringLiteral("%1 %2x%3: no valid Fovea frame").arg(name).arg(size.width()).arg(size.height()));

            if (!options.oversampling || size != options.sizes.front())
                continue;
            for (int rpp : {1, 4, 16}) {
                const FloatImage sameRays = bench.reference(name, rpp);
                for (int step : {1, 2, 4}) {
                    Timed t;
                    for (int i = 0; i < std::max(1, options.frames / 2); ++i)
                        bench.foveaFrame(bench.settings(rpp, step), t);
                    BenchRow row = makeRow(name, size, "fovea-cpu", "oversampling", t, ref, nullptr, options.threads, rpp, step);
                    row.psnrRefSameRays = compareToReference(t.rgba.data(), size.width() * 4, sameRays,
                                                             {0, 0, size.width(), size.height()})
                                              .psnr;
                    rows.push_back(row);
                    std::printf("oversampling %-10s %dx%d rpp %2d step %d: %8.1f ms  %6.2f dB vs reference, %6.2f dB "
                                "vs the same rays\n",
                                qPrintable(name), size.width(), size.height(), rpp, step, row.msMedian, row.psnrRef,
                                row.psnrRefSameRays);
                    std::fflush(stdout);
                }
            }
        }
    }
    return rows;
}

} // namespace fovea::bench
