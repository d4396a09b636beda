#include "ClassificationSuite.h"

#include "BenchCommon.h"

#include "ContextPass.h"
#include "CpuRayCaster.h"
#include "CpuSceneRenderer.h"
#include "GlContext.h"
#include "Median.h"
#include "Scene.h"
#include "VolumeLoader.h"
#include "VtkBaseline.h"

#include <QElapsedTimer>
#include <QFileInfo>

#include <cstdio>
#include <functional>
#include <memory>

namespace fovea::bench {
namespace {

struct Frames {
    std::vector<double> ms;
    std::vector<uint8_t> rgba;
};

class ClassificationBench {
  public:
    ClassificationBench(const QString& name, const Scene& scene, const Volume& volume, const BenchOptions& options)
        : m_name(name), m_scene(scene), m_volume(volume), m_blocks(volume), m_tf(scene.tf, volume, m_blocks),
          m_options(options) {}

    QSize size() const { return {m_scene.viewportWidth, m_scene.viewportHeight}; }
    Camera camera() const { return sceneCamera(m_scene, m_volume); }
    RayCastSettings settings(Classification c, int rpp = 1, int stepFactor = 1) const {
        RayCastSettings s = sceneSettings(m_scene, m_volume);
        s.threads = m_options.threads;
        s.classification = c;
        s.raysPerPixel = rpp;
        s.stepFactor = stepFactor;
        return s;
    }
    const FloatImage& reference() {
        if (!m_reference) {
            std::fprintf(stderr, "  %s reference (cached in %s)...\n", qPrintable(m_name), qPrintable(m_options.cacheDir));
            m_reference = sceneReference(m_options, m_name, m_scene, m_volume, m_blocks, camera(),
                                         settings(Classification::Post));
        }
        return *m_reference;
    }
    // One ray per pixel at dt/8: the error of integration along each ray
    // alone, for rows cast with one ray per pixel.
    const FloatImage& sameRaysReference() {
        if (!m_sameRays) {
            BenchOptions one = m_options;
            one.referenceRays = 1;
            m_sameRays = sceneReference(one, m_name, m_scene, m_volume, m_blocks, camera(), settings(Classification::Post));
        }
        return *m_sameRays;
    }
    void cpuFrame(const RayCastSettings& s, Frames& out) const {
        const int w = m_scene.viewportWidth, h = m_scene.viewportHeight;
        out.rgba.assign(size_t(w) * size_t(h) * 4, 0);
        QElapsedTimer t;
        t.start();
        CpuRayCaster(m_volume, m_blocks).render(camera(), w, h, {0, 0, w, h}, m_tf, s, out.rgba.data(), w * 4);
        out.ms.push_back(double(t.nsecsElapsed()) / 1e6);
    }
    BenchRow row(const QString& renderer, const QString& variant, const RayCastSettings& s, const Frames& f) {
        BenchRow r;
        r.suite = "classification";
        r.scene = m_name;
        r.width = size().width();
        r.height = size().height();
        r.renderer = renderer;
        r.variant = variant;
        r.raysPerPixel = s.raysPerPixel;
        r.stepFactor = s.stepFactor;
        r.threads = m_options.threads;
        setTimes(r, f.ms);
        setErrors(r, f.rgba, size(), reference(), {});
        if (s.raysPerPixel == 1)
            r.psnrRefSameRays = compareToReference(f.rgba.data(), int64_t(size().width()) * 4, sameRaysReference(),
                                                   {0, 0, size().width(), size().height()})
                                    .psnr;
        return r;
    }
    const QString& name() const { return m_name; }
    const Scene& scene() const { return m_scene; }
    const PreparedTransferFunction& tf() const { return m_tf; }

  private:
    QString m_name;
    Scene m_scene;
    const Volume& m_volume;
    MinMaxBlocks m_blocks;
    PreparedTransferFunction m_tf;
    const BenchOptions& m_options;
    std::optional<FloatImage> m_reference, m_sameRays;
};

// Post and pre-integrated frames of one setting, interleaved after a warm-up each.
void interleave(int frames, const std::function<void(Classification, Frames&)>& frame, Frames& post, Frames& pre) {
    frame(Classification::Post, post);
    frame(Classification::Preintegrated, pre);
    post.ms.clear();
    pre.ms.clear();
    for (int i = 0; i < frames; ++i) {
        frame(Classification::Post, post);
        frame(Classification::Preintegrated, pre);
    }
}

void print(const char* pass, const ClassificationBench& b, const BenchRow& post, const BenchRow& pre) {
    std::printf("classification %s %-6s %dx%d rpp %2d step %d: post %7.1f ms %5.1f dB | pre-integrated %7.1f ms "
                "%5.1f dB | gain %+5.2f dB for %.2fx the time | along the same rays: post %5.1f dB, pre %5.1f dB\n",
                pass, qPrintable(b.name()), post.width, post.height, post.raysPerPixel, post.stepFactor, post.msMedian,
                post.psnrRef, pre.msMedian, pre.psnrRef, pre.psnrRef - post.psnrRef, pre.msMedian / post.msMedian,
                post.psnrRefSameRays, pre.psnrRefSameRays);
    std::fflush(stdout);
}

void runCpu(ClassificationBench& b, const BenchOptions& options, std::vector<BenchRow>& rows) {
    for (int rpp : {1, 4})
        for (int step : {1, 2, 4}) {
            Frames post, pre;
            interleave(options.frames, [&](Classification c, Frames& out) { b.cpuFrame(b.settings(c, rpp, step), out); },
                       post, pre);
            rows.push_back(b.row("fovea-cpu", "post", b.settings(Classification::Post, rpp, step), post));
            rows.push_back(b.row("fovea-cpu", "preintegrated", b.settings(Classification::Preintegrated, rpp, step), pre));
            print("cpu", b, rows[rows.size() - 2], rows.back());
        }
}

// VTK's fixed-point mapper beside the pre-integrated CPU pass, frame for frame.
void runVtk(ClassificationBench& b, const Volume& volume, const BenchOptions& options, std::vector<BenchRow>& rows) {
    VtkBaseline vtk(volume, VtkBaseline::Mapper::FixedPoint, options.threads);
    const RayCastSettings s = b.settings(Classification::Preintegrated);
    vtk.setScene(b.camera(), b.size().width(), b.size().height(), b.scene().tf, s.sampleDistance,
                 s.opacityUnitDistance, b.scene().background);
    Frames fovea, theirs;
    vtk.render();
    b.cpuFrame(s, fovea);
    fovea.ms.clear();
    for (int i = 0; i < options.frames; ++i) {
        b.cpuFrame(s, fovea);
        theirs.ms.push_back(vtk.render());
    }
    theirs.rgba = vtk.rgba();
    const BenchRow ours = b.row("fovea-cpu", "preintegrated", s, fovea);
    rows.push_back(b.row("vtk-fixed-point", "post", s, theirs));
    std::printf("classification vtk %-6s: vtk fixed-point %7.1f ms %5.1f dB | fovea pre-integrated %7.1f ms %5.1f dB "
                "| speed-up %.2fx\n",
                qPrintable(b.name()), rows.back().msMedian, rows.back().psnrRef, ours.msMedian, ours.psnrRef,
                rows.back().msMedian / ours.msMedian);
    std::fflush(stdout);
}

void runGpu(ClassificationBench& b, std::shared_ptr<const Volume> volume, OffscreenGl& gl, double budgetMiB,
            const BenchOptions& options, std::vector<BenchRow>& rows) {
    gl.makeCurrent();
    ContextPass pass(volume);
    pass.build(int64_t(budgetMiB * double(1 << 20)), queryGlLimits().maxTexture3D);
    pass.setTransferFunction(b.scene().tf);
    const int w = b.size().width(), h = b.size().height();
    Frames post, pre;
    interleave(options.frames, [&](Classification c, Frames& out) {
        out.ms.push_back(pass.render(b.camera(), w, h, b.settings(c)));
        out.rgba = bytesOf(pass.readFrame());
    }, post, pre);
    BenchRow p = b.row("fovea-gpu", "post", b.settings(Classification::Post), post);
    BenchRow q = b.row("fovea-gpu", "preintegrated", b.settings(Classification::Preintegrated), pre);
    for (BenchRow* r : {&p, &q}) {
        r->budgetMiB = budgetMiB;
        r->contextScale = pass.scale().factor;
    }
    rows.push_back(p);
    rows.push_back(q);
    std::printf("  context volume s = %.3f at %g MiB\n", pass.scale().factor, budgetMiB);
    print("gpu", b, p, q);
}

// The table's size against its build time (2 threads, median of 5) and the
// CPU pass's error with it.
void runTableSizes(ClassificationBench& b, const BenchOptions& options, std::vector<BenchRow>& rows) {
    const RayCastSettings base = b.settings(Classification::Preintegrated);
    const double ratio = base.sampleDistance / base.opacityUnitDistance;
    for (int bins : {128, 256, 512, 1024}) {
        std::vector<double> buildMs;
        size_t bytes = 0; // the table's entries and refine flags
        for (int i = 0; i < 5; ++i) {
            QElapsedTimer t;
            t.start();
            const PreintegrationTable table(b.tf().table, ratio, bins, 2);
            buildMs.push_back(double(t.nsecsElapsed()) / 1e6);
            bytes = table.entries().size() * sizeof(ClassifiedSample) + table.refineFlags().size();
        }
        RayCastSettings s = base;
        s.preintegrationBins = bins;
        Frames f;
        for (int i = 0; i <= options.frames; ++i)
            b.cpuFrame(s, f);
        f.ms.erase(f.ms.begin());
        BenchRow r = b.row("fovea-cpu", QStringLiteral("preintegrated-%1-bins").arg(bins), s, f);
        r.cpuMsMedian = median(buildMs); // this row's build time of the table
        rows.push_back(r);
        std::printf("classification table %-6s %4d bins (%d stored values, bin %d): build %6.1f ms, frame %7.1f ms "
                    "%5.1f dB (same rays %5.1f dB), %.1f MiB\n",
                    qPrintable(b.name()), bins, b.tf().table.size(),
                    PreintegrationTable::binWidthFor(b.tf().table.size(), bins), r.cpuMsMedian, r.msMedian, r.psnrRef,
                    r.psnrRefSameRays, double(bytes) / double(1 << 20));
        std::fflush(stdout);
    }
}

// Refinement's threshold (1: none) against its cost and gain, each frame
// beside a post-classified one at step 1, one ray per pixel.
void runRefineThresholds(ClassificationBench& b, const BenchOptions& options, std::vector<BenchRow>& rows) {
    for (float threshold : {1.0f, 0.2f, 0.1f, 0.05f, 0.02f, 0.01f}) {
        RayCastSettings pre = b.settings(Classification::Preintegrated);
        pre.refineThreshold = threshold;
        const RayCastSettings post = b.settings(Classification::Post);
        Frames p, q;
        interleave(options.frames,
                   [&](Classification c, Frames& out) { b.cpuFrame(c == Classification::Post ? post : pre, out); }, p, q);
        const BenchRow base = b.row("fovea-cpu", "post", post, p);
        BenchRow r = b.row("fovea-cpu", QStringLiteral("preintegrated-refine-%1").arg(double(threshold)), pre, q);
        rows.push_back(r);
        std::printf("classification refine %-6s threshold %4.2f: %7.1f ms (%.2fx post's %.1f ms) %5.1f dB, along the "
                    "same rays %5.1f dB (post %5.1f dB)\n",
                    qPrintable(b.name()), double(threshold), r.msMedian, r.msMedian / base.msMedian, base.msMedian,
                    r.psnrRef, r.psnrRefSameRays, base.psnrRefSameRays);
        std::fflush(stdout);
    }
}

} // namespace

std::vector<BenchRow> runClassificationSuite(const BenchOptions& options, double budgetMiB, QStringList& failures) {
    std::vector<BenchRow> rows;
    OffscreenGl gl;
    for (const QString& file : options.scenes) {
        const auto [name, scene, volume] = loadBenchScene(file);
        ClassificationBench bench(name, scene, *volume, options);
        runCpu(bench, options, rows);
        runVtk(bench, *volume, options, rows);
        runGpu(bench, volume, gl, budgetMiB, options, rows);
        runTableSizes(bench, options, rows);
        runRefineThresholds(bench, options, rows);
    }
    flagInvalidFrames("classification", rows, failures);
    return rows;
}

} // namespace fovea::bench
