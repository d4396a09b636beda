#include "HybridSuite.h"

#include "BenchCommon.h"

#include "ContextPass.h"
#include "CpuRayCaster.h"
#include "CpuSceneRenderer.h"
#include "GlContext.h"
#include "ReferenceRenderer.h"
#include "Scene.h"
#include "VolumeLoader.h"
#include "VtkBaseline.h"

#include <QElapsedTimer>
#include <QFileInfo>
#include <QImage>
#include <QSize>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace fovea::bench {
namespace {

double msSince(const QElapsedTimer& t) { return double(t.nsecsElapsed()) / 1e6; }

struct Measured {
    std::vector<double> ms;
    std::vector<uint8_t> rgba;
};

class HybridSceneBench {
  public:
    HybridSceneBench(const QString& name, const Scene& scene, std::shared_ptr<const Volume> volume,
                     const BenchOptions& options)
        : m_name(name), m_scene(scene), m_volume(std::move(volume)), m_blocks(*m_volume),
          m_tf(scene.tf, *m_volume, m_blocks), m_options(options) {}

    void run(OffscreenGl& gl, double budgetMiB, const std::vector<double>& fractions, std::vector<BenchRow>& rows) {
        gl.makeCurrent();
        ContextPass pass(m_volume);
        pass.build(int64_t(budgetMiB * double(1 << 20)), queryGlLimits().maxTexture3D);
        pass.setTransferFunction(m_scene.tf);
        std::fprintf(stderr, " budget %g MiB: s = %.3f\n", budgetMiB, pass.scale().factor);
        for (QSize size : m_options.sizes)
            runSize(gl, pass, budgetMiB, size, fractions, rows);
        gl.makeCurrent();
    }

  private:
    void runSize(OffscreenGl& gl, ContextPass& pass, double budgetMiB, QSize size,
                 const std::vector<double>& fractions, std::vector<BenchRow>& rows) {
        m_scene.viewportWidth = size.width();
        m_scene.viewportHeight = size.height();
        const int w = size.width(), h = size.height();
        const Camera camera = sceneCamera(m_scene, *m_volume);
        RayCastSettings settings = sceneSettings(m_scene, *m_volume);
        settings.threads = m_options.threads;
        const FloatImage ref = reference(camera, settings);
        gl.makeCurrent(); // VTK's windows take the current context when they come and go
        pass.render(camera, w, h, settings); // upload and shader compile
        for (double fraction : fractions) {
            const PixelRect roi = centredRoi(w, h, fraction);
            // The ROI moved by a tenth of its width: only the strip it uncovers is new.
            const PixelRect moved{roi.x + roi.width / 10, roi.y, roi.width, roi.height};
            Measured cameraMoved, roiOnly, roiScratch;
            for (int i = 0; i < m_options.frames; ++i) {
                cameraMoved.ms.push_back(hybridFrame(gl, pass, camera, settings, roi, cameraMoved.rgba));
                roiOnly.ms.push_back(roiOnlyFrame(camera, settings, roi, moved));
                roiScratch.ms.push_back(roiOnlyFrame(camera, settings, {0, 0, 0, 0}, roi));
            }
            rows.push_back(row(size, "fovea-hybrid", "camera-moved", budgetMiB, pass.scale().factor, fraction,
                               cameraMoved, ref, roi));
            roiOnly.rgba = roiScratch.rgba = cameraMoved.rgba;
            rows.push_back(row(size, "fovea-hybrid", "roi-only", budgetMiB, pass.scale().factor, fraction,
                               roiOnly, ref, roi));
            rows.push_back(row(size, "fovea-hybrid", "roi-from-scratch", budgetMiB, pass.scale().factor, fraction,
                               roiScratch, ref, roi));
            const BenchRow& moving = rows[rows.size() - 3];
            std::printf("hybrid %-10s %4dx%-4d budget %4g MiB roi %5.1f %%: camera-moved %7.1f ms (%5.1f dB, roi %5.1f dB)  "
                        "roi-only (drag, cache on) %7.1f ms  roi from scratch (cache off) %7.1f ms\n",
                        qPrintable(m_name), w, h, budgetMiB, fraction * 100, moving.msMedian, moving.psnrRef,
                        moving.psnrRefRoi, rows[rows.size() - 2].msMedian, rows.back().msMedian);
            std::fflush(stdout);
        }
        const size_t first = rows.size();
        baselines(gl, pass, camera, settings, budgetMiB, size, ref, rows);
        summarise(rows, first - fractions.size() * 3, first, rows[first].msMedian);
    }

    // R^2 of the hybrid frame time against ROI area, and where the hybrid
    // frame stops beating the CPU-only one.
    void summarise(const std::vector<BenchRow>& rows, size_t begin, size_t end, double cpuOnlyMs) const {
        for (const char* variant : {"camera-moved", "roi-only", "roi-from-scratch"}) {
            std::vector<double> x, y;
            double crossover = std::nan("");
            for (size_t k = begin; k < end; ++k)
                if (rows[k].variant == variant) {
                    x.push_back(rows[k].roiFraction);
                    y.push_back(rows[k].msMedian);
                    if (std::isnan(crossover) && rows[k].msMedian >= cpuOnlyMs)
                        crossover = rows[k].roiFraction;
                }
            std::printf("hybrid %-10s %s: linear in ROI area with R^2 = %.3f; stops beating CPU-only (%.1f ms) at %s\n",
                        qPrintable(m_name), variant, rSquared(x, y), cpuOnlyMs,
                        std::isnan(crossover) ? "no ROI size measured" : qPrintable(QString::number(crossover * 100) + " %"));
        }
    }

    static double rSquared(const std::vector<double>& x, const std::vector<double>& y) {
        const double n = double(x.size());
        double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
        for (size_t i = 0; i < x.size(); ++i) {
            sx += x[i];
            sy += y[i];
            sxx += x[i] * x[i];
            sxy += x[i] * y[i];
            syy += y[i] * y[i];
        }
        const double cov = n * sxy - sx * sy, vx = n * sxx - sx * sx, vy = n * syy - sy * sy;
        return vx > 0 && vy > 0 ? cov * cov / (vx * vy) : std::nan("");
    }

    // Context over the whole view, then the ROI on the CPU, composed.
    double hybridFrame(OffscreenGl& gl, ContextPass& pass, const Camera& camera, const RayCastSettings& s,
                       PixelRect roi, std::vector<uint8_t>& out) {
        const int w = m_scene.viewportWidth, h = m_scene.viewportHeight;
        QElapsedTimer t;
        t.start();
        gl.makeCurrent();
        pass.render(camera, w, h, s);
        const QImage context = pass.readFrame();
        out.assign(context.constBits(), context.constBits() + context.sizeInBytes());
        if (roi.area() > 0)
            CpuRayCaster(*m_volume, m_blocks).render(camera, w, h, roi, m_tf, s, out.data(), int64_t(w) * 4);
        return msSince(t);
    }

    // The ROI moved with the camera still: the CPU renders only the strip the
    // cache lacks, and the frame is composed again.
    double roiOnlyFrame(const Camera& camera, const RayCastSettings& s, PixelRect from, PixelRect to) {
        const int w = m_scene.viewportWidth, h = m_scene.viewportHeight;
        std::vector<uint8_t> scratch(size_t(w) * size_t(h) * 4);
        QElapsedTimer t;
        t.start();
        const int x0 = std::max(from.x + from.width, to.x), x1 = to.x + to.width;
        const PixelRect strip{x0, to.y, std::max(0, x1 - x0), to.height};
        if (strip.area() > 0)
            CpuRayCaster(*m_volume, m_blocks).render(camera, w, h, strip, m_tf, s, scratch.data(), int64_t(w) * 4);
        return msSince(t);
    }

    void baselines(OffscreenGl& gl, ContextPass& pass, const Camera& camera, const RayCastSettings& s,
                   double budgetMiB, QSize size, const FloatImage& ref, std::vector<BenchRow>& rows) {
        const int w = size.width(), h = size.height();
        Measured cpuOnly, gpuOnly, vtkFixed, vtkGpu;
        auto fixedMapper = std::make_unique<VtkBaseline>(*m_volume, VtkBaseline::Mapper::FixedPoint, m_options.threads);
        VtkBaseline& fixed = *fixedMapper;
        const Volume contextVolume = makeContextVolume(*m_volume, pass.scale());
        auto gpuMapper = std::make_unique<VtkBaseline>(contextVolume, VtkBaseline::Mapper::Gpu, m_options.threads);
        for (VtkBaseline* v : {&fixed, gpuMapper.get()}) {
            v->setScene(camera, w, h, m_scene.tf, s.sampleDistance, s.opacityUnitDistance, m_scene.background);
            v->render();
        }
        for (int i = 0; i < m_options.frames; ++i) {
            cpuOnly.rgba.assign(size_t(w) * size_t(h) * 4, 0);
            QElapsedTimer t;
            t.start();
            CpuRayCaster(*m_volume, m_blocks).render(camera, w, h, {0, 0, w, h}, m_tf, s, cpuOnly.rgba.data(), int64_t(w) * 4);
            cpuOnly.ms.push_back(msSince(t));
            gl.makeCurrent();
            gpuOnly.ms.push_back(pass.render(camera, w, h, s));
            vtkFixed.ms.push_back(fixed.render());
            vtkGpu.ms.push_back(gpuMapper->render());
        }
        gl.makeCurrent();
        const QImage context = pass.readFrame();
        gpuOnly.rgba.assign(context.constBits(), context.constBits() + context.sizeInBytes());
        vtkFixed.rgba = fixed.rgba();
        vtkGpu.rgba = gpuMapper->rgba();
        const double sf = pass.scale().factor;
        const PixelRect none{};
        rows.push_back(row(size, "fovea-cpu-only", "whole-view", budgetMiB, sf, 1.0, cpuOnly, ref, none));
        rows.push_back(row(size, "fovea-gpu-only", "context", budgetMiB, sf, 0.0, gpuOnly, ref, none));
        rows.push_back(row(size, "vtk-fixed-point", "baseline", budgetMiB, 1.0, 1.0, vtkFixed, ref, none));
        rows.push_back(row(size, "vtk-gpu", "baseline", budgetMiB, sf, 0.0, vtkGpu, ref, none));
        for (size_t k = rows.size() - 4; k < rows.size(); ++k)
            std::printf("hybrid %-10s %4dx%-4d budget %4g MiB %-16s %7.1f ms (%5.1f dB)\n", qPrintable(m_name), w, h,
                        budgetMiB, qPrintable(rows[k].renderer), rows[k].msMedian, rows[k].psnrRef);
        std::fflush(stdout);
        gpuMapper.reset();
        fixedMapper.reset();
        gl.makeCurrent();
    }

    BenchRow row(QSize size, const QString& renderer, const QString& variant, double budgetMiB, double scale,
                 double roiFraction, const Measured& m, const FloatImage& ref, PixelRect roi) const {
        BenchRow r;
        r.suite = "hybrid";
        r.scene = m_name;
        r.width = size.width();
        r.height = size.height();
        r.renderer = renderer;
        r.variant = variant;
        r.threads = m_options.threads;
        r.budgetMiB = budgetMiB;
        r.contextScale = scale;
        r.roiFraction = roiFraction;
        setTimes(r, m.ms);
        setErrors(r, m.rgba, size, ref, roi);
        r.psnrVsVtk = std::nan("");
        return r;
    }

    FloatImage reference(const Camera& camera, const RayCastSettings& settings) const {
        return sceneReference(m_options, m_name, m_scene, *m_volume, m_blocks, camera, settings);
    }

    QString m_name;
    Scene m_scene;
    std::shared_ptr<const Volume> m_volume;
    MinMaxBlocks m_blocks;
    PreparedTransferFunction m_tf;
    const BenchOptions& m_options;
};

} // namespace

std::vector<BenchRow> runHybridSuite(const BenchOptions& options, const std::vector<double>& budgetsMiB,
                                     const std::vector<double>& roiFractions, QStringList& failures) {
    std::vector<BenchRow> rows;
    OffscreenGl gl;
    for (const QString& file : options.scenes) {
        const auto [name, scene, volume] = loadBenchScene(file);
        HybridSceneBench bench(name, scene, volume, options);
        for (double budget : budgetsMiB)
            bench.run(gl, budget, roiFractions, rows);
    }
    for (const BenchRow& r : rows)
        if (!(r.msMedian > 0) && r.variant != "roi-only")
            failures.append(QStringLiteral("hybrid %1 %2: no valid frame").arg(r.scene, r.renderer));
    return rows;
}

} // namespace fovea::bench
