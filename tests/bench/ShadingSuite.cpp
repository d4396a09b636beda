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
#include <functional>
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

// VTK's mapper twice on the same scene, shaded and not.
struct VtkPair {
    VtkBaseline on, off;
    VtkPair(const Volume& volume, VtkBaseline::Mapper mapper, const ShadingBench& bench, int threads)
        : on(volume, mapper, threads), off(volume, mapper, threads) {
        const RayCastSettings s = bench.settings(false);
        for (VtkBaseline* v : {&on, &off})
            v->setScene(bench.camera(), bench.size().width(), bench.size().height(), bench.scene().tf,
                        s.sampleDistance, s.opacityUnitDistance, bench.scene().background);
        on.setShading(bench.shading());
        off.setShading(Shading{});
    }
};

struct Measured {
    Frames on, off, vtkOn, vtkOff;
};

// A warm-up frame of Fovea's each way (VTK's are the caller's), then Fovea
// and VTK interleaved, shaded and not, frame for frame.
Measured interleave(int frames, const std::function<void(bool, Frames&)>& fovea, VtkPair& vtk) {
    Measured m;
    fovea(true, m.on);
    fovea(false, m.off);
    m.on.ms.clear();
    m.off.ms.clear();
    for (int i = 0; i < frames; ++i) {
        fovea(true, m.on);
        m.vtkOn.ms.push_back(vtk.on.render());
        fovea(false, m.off);
        m.vtkOff.ms.push_back(vtk.off.render());
    }
    m.vtkOn.rgba = vtk.on.rgba();
    m.vtkOff.rgba = vtk.off.rgba();
    return m;
}

void addRows(const char* pass, ShadingBench& bench, const char* fovea, const char* vtk, const Measured& m,
             double vtkGradientMiB, double budgetMiB, double scale, std::vector<BenchRow>& rows) {
    const QSize size = bench.size();
    const QString name = bench.name();
    const BenchRow measured[4] = {
        shadingRow(name, size, fovea, true, m.on, bench.reference(true), m.vtkOn.rgba, budgetMiB, scale),
        shadingRow(name, size, vtk, true, m.vtkOn, bench.reference(true), m.vtkOn.rgba, budgetMiB, scale),
        shadingRow(name, size, fovea, false, m.off, bench.reference(false), m.vtkOff.rgba, budgetMiB, scale),
        shadingRow(name, size, vtk, false, m.vtkOff, bench.reference(false), m.vtkOff.rgba, budgetMiB, scale)};
    rows.insert(rows.end(), std::begin(measured), std::end(measured));
    report(pass, bench, measured, vtkGradientMiB);
}

void runCpu(ShadingBench& bench, const Volume& volume, const BenchOptions& options, std::vector<BenchRow>& rows) {
    const PreparedTransferFunction tf(bench.scene().tf, volume, bench.blocks());
    const int w = bench.size().width(), h = bench.size().height();
    VtkPair vtk(volume, VtkBaseline::Mapper::FixedPoint, bench, options.threads);
    // VTK encodes its normals on its first shaded frame: what that adds is its gradients' memory.
    vtk.off.render();
    const int64_t before = residentBytes();
    vtk.on.render();
    const double vtkGradientMiB = mib(residentBytes() - before);
    const Measured m = interleave(options.frames, [&](bool shaded, Frames& out) {
        out.rgba.assign(size_t(w) * size_t(h) * 4, 0);
        QElapsedTimer t;
        t.start();
        CpuRayCaster(volume, bench.blocks())
            .render(bench.camera(), w, h, {0, 0, w, h}, tf, bench.settings(shaded), out.rgba.data(), w * 4);
        out.ms.push_back(double(t.nsecsElapsed()) / 1e6);
    }, vtk);
    addRows("cpu", bench, "fovea-cpu", "vtk-fixed-point", m, vtkGradientMiB, 0, 1, rows);
}

// The GL pass and VTK's GPU mapper on the same context volume.
void runGpu(ShadingBench& bench, std::shared_ptr<const Volume> volume, OffscreenGl& gl, double budgetMiB,
            const BenchOptions& options, std::vector<BenchRow>& rows) {
    gl.makeCurrent();
    ContextPass pass(volume);
    pass.build(int64_t(budgetMiB * double(1 << 20)), queryGlLimits().maxTexture3D);
    pass.setTransferFunction(bench.scene().tf);
    const int w = bench.size().width(), h = bench.size().height();
    {
        const Volume context = makeContextVolume(*volume, pass.scale());
        VtkPair vtk(context, VtkBaseline::Mapper::Gpu, bench, options.threads);
        vtk.on.render();
        vtk.off.render();
        const Measured m = interleave(options.frames, [&](bool shaded, Frames& out) {
            gl.makeCurrent(); // VTK makes its own context current behind Qt's back
            out.ms.push_back(pass.render(bench.camera(), w, h, bench.settings(shaded)));
            out.rgba = bytesOf(pass.readFrame());
        }, vtk);
        std::printf("  context volume s = %.3f at %g MiB\n", pass.scale().factor, budgetMiB);
        addRows("gpu", bench, "fovea-gpu", "vtk-gpu", m, 0, budgetMiB, pass.scale().factor, rows);
    }
    gl.makeCurrent(); // the pass frees its textures in its own context
}

} // namespace

std::vector<BenchRow> runShadingSuite(const BenchOptions& options, double budgetMiB, QStringList& failures) {
    std::vector<BenchRow> rows;
    OffscreenGl gl;
    for (const QString& file : options.scenes) {
        auto [name, scene, volume] = loadBenchScene(file);
        for (QSize size : options.sizes) {
            scene.viewportWidth = size.width();
            scene.viewportHeight = size.height();
            ShadingBench bench(name, scene, *volume, options);
            runCpu(bench, *volume, options, rows);
            runGpu(bench, volume, gl, budgetMiB, options, rows);
        }
    }
    flagInvalidFrames("shading", rows, failures);
    return rows;
}

} // namespace fovea::bench
