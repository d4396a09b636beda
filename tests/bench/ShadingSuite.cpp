#include "ShadingSuite.h"

#include "BenchCommon.h"

#include "ContextPass.h"
#include "CpuRayCaster.h"
#include "CpuSceneRenderer.h"
#include "GlContext.h"
#include "Scene.h"
#include "VolumeLoader.h"
#include "VtkBaseline.h"

#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>

#include <cmath>
#include <cstdio>
#include <memory>

namespace fovea::bench {
namespace {

struct Frames {
    std::vector<double> ms;
    std::vector<uint8_t> rgba;
};

// The process's resident set, from /proc (what VTK's gradient tables add).
int64_t residentBytes() {
    QFile status(QStringLiteral("/proc/self/status"));
    if (!status.open(QIODevice::ReadOnly))
        return 0;
    for (const QByteArray& line : status.readAll().split('\n'))
        if (line.startsWith("VmRSS:"))
            return line.mid(6).trimmed().split(' ').front().toLongLong() * 1024;
    return 0;
}

double mib(int64_t bytes) { return double(bytes) / double(1 << 20); }

BenchRow shadingRow(const QString& scene, QSize size, const QString& renderer, bool shaded, const Frames& f,
                    const FloatImage& ref, const std::vector<uint8_t>& vtk, double budgetMiB = 0, double scale = 1) {
    BenchRow r;
    r.suite = "shading";
    r.scene = scene;
    r.width = size.width();
    r.height = size.height();
    r.renderer = renderer;
    r.variant = shaded ? "shaded" : "unshaded";
    r.budgetMiB = budgetMiB;
    r.contextScale = scale;
    setTimes(r, f.ms);
    setErrors(r, f.rgba, size, ref, {});
    const PixelRect whole{0, 0, size.width(), size.height()};
    r.psnrVsVtk = compareImages(f.rgba.data(), size.width() * 4, vtk.data(), size.width() * 4, whole).psnr;
    return r;
}

// One scene at one size: the shaded and unshaded frames of one pass (Fovea's
// and VTK's), interleaved, and their rows.
class ShadingBench {
  public:
    ShadingBench(const QString& name, const Scene& scene, const Volume& volume, const BenchOptions& options)
        : m_name(name), m_scene(scene), m_volume(volume), m_blocks(volume), m_options(options) {
        m_shading.enabled = true; // VTK's four default terms
    }

    QSize size() const { return {m_scene.viewportWidth, m_scene.viewportHeight}; }
    Camera camera() const { return sceneCamera(m_scene, m_volume); }
    RayCastSettings settings(bool shaded) const {
        RayCastSettings s = sceneSettings(m_scene, m_volume);
        s.threads = m_options.threads;
        s.shading = shaded ? m_shading : Shading{};
        return s;
    }
    const FloatImage& reference(bool shaded) {
        std::optional<FloatImage>& ref = shaded ? m_shadedRef : m_flatRef;
        if (!ref) {
            std::fprintf(stderr, "  %s reference (cached in %s)...\n", shaded ? "shaded" : "unshaded",
                         qPrintable(m_options.cacheDir));
            ref = sceneReference(m_options, m_name, m_scene, m_volume, m_blocks, camera(), settings(shaded));
        }
        return *ref;
    }
    const Shading& shading() const { return m_shading; }
    const MinMaxBlocks& blocks() const { return m_blocks; }
    const QString& name() const { return m_name; }
    const Scene& scene() const { return m_scene; }

  private:
    QString m_name;
    Scene m_scene;
    const Volume& m_volume;
    MinMaxBlocks m_blocks;
    const BenchOptions& m_options;
    Shading m_shading;
    std::optional<FloatImage> m_shadedRef, m_flatRef;
};

void report(const char* pass, ShadingBench& bench, const BenchRow rows[4], double vtkGradientMiB) {
    const BenchRow &on = rows[0], &vtkOn = rows[1], &off = rows[2], &vtkOff = rows[3];
    std::printf("shading %s %-10s %4dx%-4d fovea on %7.1f ms (%5.1f dB) off %7.1f ms (%5.1f dB), shading costs "
                "%.2fx | vtk on %7.1f ms (%5.1f dB) off %7.1f ms (%5.1f dB), shading costs %.2fx | speed-up on "
                "%.2fx | gradients: fovea 0 MiB, vtk +%.1f MiB resident\n",
                pass, qPrintable(bench.name()), on.width, on.height, on.msMedian, on.psnrRef, off.msMedian,
                off.psnrRef, on.msMedian / off.msMedian, vtkOn.msMedian, vtkOn.psnrRef, vtkOff.msMedian,
                vtkOff.psnrRef, vtkOn.msMedian / vtkOff.msMedian, vtkOn.msMedian / on.msMedian, vtkGradientMiB);
    std::fflush(stdout);
}

void runCpu(ShadingBench& bench, const Volume& volume, const BenchOptions& options, std::vector<BenchRow>& rows) {
    const PreparedTransferFunction tf(bench.scene().tf, volume, bench.blocks());
    const QSize size = bench.size();
    const int w = size.width(), h = size.height();
    VtkBaseline vtkOn(volume, VtkBaseline::Mapper::FixedPoint, options.threads);
    VtkBaseline vtkOff(volume, VtkBaseline::Mapper::FixedPoint, options.threads);
    for (VtkBaseline* v : {&vtkOn, &vtkOff})
        v->setScene(bench.camera(), w, h, bench.scene().tf, bench.settings(false).sampleDistance,
                    bench.settings(false).opacityUnitDistance, bench.scene().background);
    vtkOn.setShading(bench.shading());
    vtkOff.setShading(Shading{});
    auto fovea = [&](bool shaded, Frames& out) {
        out.rgba.assign(size_t(w) * size_t(h) * 4, 0);
        QElapsedTimer t;
        t.start();
        CpuRayCaster(volume, bench.blocks())
            .render(bench.camera(), w, h, {0, 0, w, h}, tf, bench.settings(shaded), out.rgba.data(), w * 4);
        out.ms.push_back(double(t.nsecsElapsed()) / 1e6);
    };
    Frames on, off, vOn, vOff;
    // Warm-up frames (VTK encodes its normals on the first shaded one), then interleaved.
    vtkOff.render();
    const int64_t before = residentBytes();
    vtkOn.render();
    const double vtkGradientMiB = mib(residentBytes() - before);
    fovea(true, on);
    fovea(false, off);
    on.ms.clear();
    off.ms.clear();
    for (int i = 0; i < options.frames; ++i) {
        fovea(true, on);
        vOn.ms.push_back(vtkOn.render());
        fovea(false, off);
        vOff.ms.push_back(vtkOff.render());
    }
    vOn.rgba = vtkOn.rgba();
    vOff.rgba = vtkOff.rgba();
    const BenchRow measured[4] = {
        shadingRow(bench.name(), size, "fovea-cpu", true, on, bench.reference(true), vOn.rgba),
        shadingRow(bench.name(), size, "vtk-fixed-point", true, vOn, bench.reference(true), vOn.rgba),
        shadingRow(bench.name(), size, "fovea-cpu", false, off, bench.reference(false), vOff.rgba),
        shadingRow(bench.name(), size, "vtk-fixed-point", false, vOff, bench.reference(false), vOff.rgba)};
    rows.insert(rows.end(), std::begin(measured), std::end(measured));
    report("cpu", bench, measured, vtkGradientMiB);
}

// The GL pass and VTK's GPU mapper on the same context volume.
void runGpu(ShadingBench& bench, std::shared_ptr<const Volume> volume, OffscreenGl& gl, double budgetMiB,
            const BenchOptions& options, std::vector<BenchRow>& rows) {
    gl.makeCurrent();
    ContextPass pass(volume);
    pass.build(int64_t(budgetMiB * double(1 << 20)), queryGlLimits().maxTexture3D);
    pass.setTransferFunction(bench.scene().tf);
    const QSize size = bench.size();
    const int w = size.width(), h = size.height();
    {
        VtkBaseline vtkOn(pass.contextVolume(), VtkBaseline::Mapper::Gpu, options.threads);
        VtkBaseline vtkOff(pass.contextVolume(), VtkBaseline::Mapper::Gpu, options.threads);
        for (VtkBaseline* v : {&vtkOn, &vtkOff})
            v->setScene(bench.camera(), w, h, bench.scene().tf, bench.settings(false).sampleDistance,
                        bench.settings(false).opacityUnitDistance, bench.scene().background);
        vtkOn.setShading(bench.shading());
        vtkOff.setShading(Shading{});
        Frames on, off, vOn, vOff;
        auto fovea = [&](bool shaded, Frames& out) {
            gl.makeCurrent(); // VTK makes its own context current behind Qt's back
            out.ms.push_back(pass.render(bench.camera(), w, h, bench.settings(shaded)));
            out.rgba = bytesOf(pass.readFrame());
        };
        fovea(true, on);
        fovea(false, off);
        vtkOn.render();
        vtkOff.render();
        on.ms.clear();
        off.ms.clear();
        for (int i = 0; i < options.frames; ++i) {
            fovea(true, on);
            vOn.ms.push_back(vtkOn.render());
            fovea(false, off);
            vOff.ms.push_back(vtkOff.render());
        }
        vOn.rgba = vtkOn.rgba();
        vOff.rgba = vtkOff.rgba();
        const double s = pass.scale().factor;
        const BenchRow measured[4] = {
            shadingRow(bench.name(), size, "fovea-gpu", true, on, bench.reference(true), vOn.rgba, budgetMiB, s),
            shadingRow(bench.name(), size, "vtk-gpu", true, vOn, bench.reference(true), vOn.rgba, budgetMiB, s),
            shadingRow(bench.name(), size, "fovea-gpu", false, off, bench.reference(false), vOff.rgba, budgetMiB, s),
            shadingRow(bench.name(), size, "vtk-gpu", false, vOff, bench.reference(false), vOff.rgba, budgetMiB, s)};
        rows.insert(rows.end(), std::begin(measured), std::end(measured));
        std::printf("  context volume s = %.3f at %g MiB\n", s, budgetMiB);
        report("gpu", bench, measured, 0);
    }
    gl.makeCurrent(); // the pass frees its textures in its own context
}

} // namespace

std::vector<BenchRow> runShadingSuite(const BenchOptions& options, double budgetMiB, QStringList& failures) {
    std::vector<BenchRow> rows;
    OffscreenGl gl;
    for (const QString& file : options.scenes) {
        const QString name = QFileInfo(file).completeBaseName();
        Scene scene = Scene::load(file);
        std::fprintf(stderr, "scene %s: loading %s\n", qPrintable(name), qPrintable(scene.volume));
        const std::shared_ptr<const Volume> volume = loadVolume(scene.volume).volume;
        for (QSize size : options.sizes) {
            scene.viewportWidth = size.width();
            scene.viewportHeight = size.height();
            ShadingBench bench(name, scene, *volume, options);
            runCpu(bench, *volume, options, rows);
            runGpu(bench, volume, gl, budgetMiB, options, rows);
        }
    }
    for (const BenchRow& r : rows)
        if (!(r.msMedian > 0) || !(r.psnrRef > 0))
            failures.append(QStringLiteral("shading %1 %2 %3: no valid frame").arg(r.scene, r.renderer, r.variant));
    return rows;
}

} // namespace fovea::bench
