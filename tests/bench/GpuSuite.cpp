#include "GpuSuite.h"

#include "BenchCommon.h"

#include "ContextPass.h"
#include "CpuSceneRenderer.h"
#include "GlContext.h"
#include "ReferenceRenderer.h"
#include "Scene.h"
#include "VolumeLoader.h"
#include "VtkBaseline.h"

#include <QFileInfo>
#include <QSize>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fovea::bench {
namespace {

struct Frames {
    std::vector<double> ms;
    std::vector<uint8_t> rgba;
};

BenchRow gpuRow(const QString& scene, QSize size, const QString& renderer, double budgetMiB,
                const ContextScale& scale, const Frames& f, const FloatImage& ref, const std::vector<uint8_t>& vtk) {
    BenchRow r;
    r.suite = "gpu";
    r.scene = scene;
    r.width = size.width();
    r.height = size.height();
    r.renderer = renderer;
    r.variant = QStringLiteral("budget-%1").arg(budgetMiB);
    r.budgetMiB = budgetMiB;
    r.contextScale = scale.factor;
    setTimes(r, f.ms);
    setErrors(r, f.rgba, size, ref, centredRoi(size.width(), size.height(), 0.2));
    const PixelRect whole{0, 0, size.width(), size.height()};
    r.psnrVsVtk = compareImages(f.rgba.data(), size.width() * 4, vtk.data(), size.width() * 4, whole).psnr;
    return r;
}

class GpuSceneBench {
  public:
    GpuSceneBench(const QString& name, const Scene& scene, std::shared_ptr<const Volume> volume,
                  const BenchOptions& options)
        : m_name(name), m_scene(scene), m_volume(std::move(volume)), m_blocks(*m_volume), m_options(options) {}

    void run(OffscreenGl& gl, double budgetMiB, std::vector<BenchRow>& rows, QStringList& failures) {
        // VTK makes its own context current behind Qt's back: ours is made
        // current again before every GL call of the context pass.
        gl.makeCurrent();
        const GlLimits limits = queryGlLimits();
        ContextPass pass(m_volume);
        pass.build(int64_t(budgetMiB * double(1 << 20)), limits.maxTexture3D);
        pass.setTransferFunction(m_scene.tf);
        const ContextScale& s = pass.scale();
        std::fprintf(stderr, " budget %g MiB: s = %.3f, context %lld x %lld x %lld\n", budgetMiB, s.factor,
                     qlonglong(s.dims.x), qlonglong(s.dims.y), qlonglong(s.dims.z));
        const Volume context = makeContextVolume(*m_volume, s); // VTK gets the same voxels
        auto vtkMapper = std::make_unique<VtkBaseline>(context, VtkBaseline::Mapper::Gpu, m_options.threads);
        VtkBaseline& vtk = *vtkMapper;
        for (QSize size : m_options.sizes) {
            m_scene.viewportWidth = size.width();
            m_scene.viewportHeight = size.height();
            const Camera camera = sceneCamera(m_scene, *m_volume);
            RayCastSettings settings = sceneSettings(m_scene, *m_volume);
            settings.threads = m_options.threads;
            const FloatImage ref = reference(camera, settings);
            vtk.setScene(camera, size.width(), size.height(), m_scene.tf, settings.sampleDistance,
                         settings.opacityUnitDistance, m_scene.background);
            Frames fovea, vtkFrames;
            gl.makeCurrent();
            pass.render(camera, size.width(), size.height(), settings); // shader compile, upload
            vtk.render();
            for (int i = 0; i < m_options.frames; ++i) {
                gl.makeCurrent();
                fovea.ms.push_back(pass.render(camera, size.width(), size.height(), settings));
                vtkFrames.ms.push_back(vtk.render());
            }
            gl.makeCurrent();
            fovea.rgba = bytesOf(pass.readFrame());
            vtkFrames.rgba = vtk.rgba();
            rows.push_back(gpuRow(m_name, size, "fovea-gpu", budgetMiB, s, fovea, ref, vtkFrames.rgba));
            rows.push_back(gpuRow(m_name, size, "vtk-gpu", budgetMiB, s, vtkFrames, ref, vtkFrames.rgba));
            const BenchRow& f = rows[rows.size() - 2];
            const BenchRow& v = rows.back();
            std::printf("gpu %-10s %4dx%-4d budget %4g MiB s %.3f  fovea %7.1f ms (%5.1f dB)  vtk-gpu %7.1f ms "
                        "(%5.1f dB)  speed-up %.2fx  fovea-vs-vtk %.1f dB\n",
                        qPrintable(m_name), size.width(), size.height(), budgetMiB, s.factor, f.msMedian,
                        f.psnrRef, v.msMedian, v.psnrRef, v.msMedian / f.msMedian, f.psnrVsVtk);
            std::fflush(stdout);
            if (!(f.msMedian > 0) || !(f.psnrRef > 0))
                failures.append(QStringLiteral("gpu %1 %2x%3: no valid Fovea frame").arg(m_name).arg(size.width()).arg(size.height()));
        }
        for (const QString& w : pass.warnings())
            std::fprintf(stderr, "  warning: %s\n", qPrintable(w));
        vtkMapper.reset();
        gl.makeCurrent(); // the pass frees its textures in its own context
    }

  private:
    FloatImage reference(const Camera& camera, const RayCastSettings& settings) const {
        return sceneReference(m_options, m_name, m_scene, *m_volume, m_blocks, camera, settings);
    }

    QString m_name;
    Scene m_scene;
    std::shared_ptr<const Volume> m_volume;
    MinMaxBlocks m_blocks;
    const BenchOptions& m_options;
};

} // namespace

std::vector<BenchRow> runGpuSuite(const BenchOptions& options, const std::vector<double>& budgetsMiB,
                                  QStringList& failures) {
    std::vector<BenchRow> rows;
    OffscreenGl gl;
    std::fprintf(stderr, "GL renderer: %s\n", qPrintable(queryGlLimits().renderer));
    for (const QString& file : options.scenes) {
        const auto [name, scene, volume] = loadBenchScene(file);
        GpuSceneBench bench(name, scene, volume, options);
        for (double budget : budgetsMiB)
            bench.run(gl, budget, rows, failures);
    }
    return rows;
}

} // namespace fovea::bench
