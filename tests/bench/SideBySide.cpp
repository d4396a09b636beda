#include "SideBySide.h"

#include "BenchCommon.h"

#include "ContextPass.h"
#include "CpuRayCaster.h"
#include "VtkBaseline.h"

#include <QElapsedTimer>

#include <cmath>
#include <cstdio>
#include <functional>

namespace fovea::bench {
namespace {

struct Frames {
    std::vector<double> ms;
    std::vector<uint8_t> rgba;
};

BenchRow row(const SideBySideCase& c, const QString& sceneName, const QString& renderer, const Frames& f,
             const FloatImage& ref, const std::vector<uint8_t>& vtk, double scale) {
    BenchRow r;
    r.suite = c.suite;
    r.scene = sceneName;
    r.width = c.size().width();
    r.height = c.size().height();
    r.renderer = renderer;
    r.variant = c.name.section(' ', 1);
    r.threads = c.options->threads;
    r.contextScale = scale;
    setTimes(r, f.ms);
    setErrors(r, f.rgba, c.size(), ref, {});
    const PixelRect whole{0, 0, r.width, r.height};
    r.psnrVsVtk = vtk.empty() ? std::nan("")
                              : compareImages(f.rgba.data(), r.width * 4, vtk.data(), r.width * 4, whole).psnr;
    return r;
}

// VTK's mapper as the scene has it: the same blend mode, cuts and shading.
void configure(VtkBaseline& vtk, const SideBySideCase& c) {
    vtk.setBlend(c.scene.blend);
    vtk.setCuts(c.scene.cuts);
    vtk.setShading(c.scene.shading);
}

// A warm-up frame each, then Fovea and VTK frame for frame.
void interleave(int frames, const std::function<void(Frames&)>& fovea, VtkBaseline* vtk, Frames& f, Frames& v) {
    fovea(f);
    f.ms.clear();
    if (vtk)
        vtk->render();
    for (int i = 0; i < frames; ++i) {
        fovea(f);
        if (vtk)
            v.ms.push_back(vtk->render());
    }
    if (vtk)
        v.rgba = vtk->rgba();
}

void report(const char* pass, const SideBySideCase& c, const BenchRow& fovea, const BenchRow* vtk) {
    if (vtk)
        std::printf("%s %s %-22s %4dx%-4d fovea %7.1f ms (%5.1f dB) vtk %7.1f ms (%5.1f dB) speed-up %.2fx  "
                    "fovea-vs-vtk %.1f dB\n",
                    qPrintable(c.suite), pass, qPrintable(c.name), fovea.width, fovea.height, fovea.msMedian, fovea.psnrRef, vtk->msMedian,
                    vtk->psnrRef, vtk->msMedian / fovea.msMedian, fovea.psnrVsVtk);
    else
        std::printf("%s %s %-22s %4dx%-4d fovea %7.1f ms (%5.1f dB) vtk: no such mode\n", qPrintable(c.suite), pass,
                    qPrintable(c.name), fovea.width, fovea.height, fovea.msMedian, fovea.psnrRef);
    std::fflush(stdout);
}

} // namespace

RayCastSettings SideBySideCase::settings() const {
    RayCastSettings s = sceneSettings(scene, *volume);
    s.threads = options->threads;
    return s;
}

void runSideBySide(const SideBySideCase& c, const QString& sceneName, OffscreenGl& gl, double budgetMiB,
                   std::vector<BenchRow>& rows) {
    std::fprintf(stderr, "  %s reference (cached in %s)...\n", qPrintable(c.name), qPrintable(c.options->cacheDir));
    const FloatImage ref =
        sceneReference(*c.options, sceneName, c.scene, *c.volume, *c.blocks, c.camera(), c.settings());
    runCpuSideBySide(c, sceneName, ref, rows);
    runGpuSideBySide(c, sceneName, gl, budgetMiB, ref, rows);
}

void runCpuSideBySide(const SideBySideCase& c, const QString& sceneName, const FloatImage& ref, std::vector<BenchRow>& rows) {
    const PreparedTransferFunction tf(c.scene.tf, *c.volume, *c.blocks);
    const RayCastSettings s = c.settings();
    const bool vtkHasIt = c.scene.blend != Blend::Average; // the fixed-point mapper has no mean
    std::optional<VtkBaseline> vtk;
    if (vtkHasIt) {
        vtk.emplace(*c.volume, VtkBaseline::Mapper::FixedPoint, c.options->threads);
        vtk->setScene(c.camera(), c.size().width(), c.size().height(), c.scene.tf, s.sampleDistance,
                      s.opacityUnitDistance, c.scene.background);
        configure(*vtk, c);
    }
    const int w = c.size().width(), h = c.size().height();
    Frames f, v;
    interleave(c.options->frames, [&](Frames& out) {
        out.rgba.assign(size_t(w) * size_t(h) * 4, 0);
        QElapsedTimer t;
        t.start();
        CpuRayCaster(*c.volume, *c.blocks).render(c.camera(), w, h, {0, 0, w, h}, tf, s, out.rgba.data(), w * 4);
        out.ms.push_back(double(t.nsecsElapsed()) / 1e6);
    }, vtk ? &*vtk : nullptr, f, v);
    rows.push_back(row(c, sceneName, "fovea-cpu", f, ref, v.rgba, 1));
    if (vtkHasIt)
        rows.push_back(row(c, sceneName, "vtk-fixed-point", v, ref, v.rgba, 1));
    report("cpu", c, rows[rows.size() - (vtkHasIt ? 2 : 1)], vtkHasIt ? &rows.back() : nullptr);
}

void runGpuSideBySide(const SideBySideCase& c, const QString& sceneName, OffscreenGl& gl, double budgetMiB, const FloatImage& ref,
            std::vector<BenchRow>& rows) {
    gl.makeCurrent();
    {
        ContextPass pass(c.volume);
        pass.build(int64_t(budgetMiB * double(1 << 20)), queryGlLimits().maxTexture3D);
        pass.setTransferFunction(c.scene.tf);
        const RayCastSettings s = c.settings();
        const Volume context = makeContextVolume(*c.volume, pass.scale());
        VtkBaseline vtk(context, VtkBaseline::Mapper::Gpu, c.options->threads);
        vtk.setScene(c.camera(), c.size().width(), c.size().height(), c.scene.tf, s.sampleDistance,
                     s.opacityUnitDistance, c.scene.background);
        configure(vtk, c);
        const int w = c.size().width(), h = c.size().height();
        Frames f, v;
        interleave(c.options->frames, [&](Frames& out) {
            gl.makeCurrent(); // VTK makes its own context current behind Qt's back
            out.ms.push_back(pass.render(c.camera(), w, h, s));
            out.rgba = bytesOf(pass.readFrame());
        }, &vtk, f, v);
        rows.push_back(row(c, sceneName, "fovea-gpu", f, ref, v.rgba, pass.scale().factor));
        rows.push_back(row(c, sceneName, "vtk-gpu", v, ref, v.rgba, pass.scale().factor));
        std::printf("  context volume s = %.3f at %g MiB\n", pass.scale().factor, budgetMiB);
        report("gpu", c, rows[rows.size() - 2], &rows.back());
        gl.makeCurrent(); // the pass frees its textures in its own context
    }
}

} // namespace fovea::bench
