#include "ProjectionSuite.h"

#include "BenchCommon.h"
#include "SideBySide.h"

#include <cstdio>

namespace fovea::bench {

std::vector<BenchRow> runProjectionSuite(const BenchOptions& options, double budgetMiB, QStringList& failures) {
    std::vector<BenchRow> rows;
    OffscreenGl gl;
    const TransferFunction angioTf = Scene::load(QStringLiteral(FOVEA_SOURCE_DIR "/tests/bench/scenes/angio.json")).tf;
    for (const QString& file : options.scenes) {
        auto [name, scene, volume] = loadBenchScene(file);
        const MinMaxBlocks blocks(*volume);
        // The classic grey MIP's window (CT angio: bone and contrast white)
        // and the angio scene's TF (transparent below 150 HU).
        const std::pair<const char*, TransferFunction> tfs[] = {
            {"ramp", TransferFunction::fromWindowLevel({300, 700})}, {"angio-tf", angioTf}};
        for (QSize size : options.sizes)
            for (const auto& [tfName, tf] : tfs)
                for (Blend blend : {Blend::Mip, Blend::MinIp, Blend::Average}) {
                    SideBySideCase c{"projection", QStringLiteral("%1 %2 %3").arg(name, tfName, blendName(blend)),
                                     scene, volume, &blocks, &options};
                    c.scene.viewportWidth = size.width();
                    c.scene.viewportHeight = size.height();
                    c.scene.tf = tf;
                    c.scene.blend = blend;
                    std::fprintf(stderr, "  %s reference (cached in %s)...\n", qPrintable(c.name),
                                 qPrintable(options.cacheDir));
                    const FloatImage ref =
                        sceneReference(options, name, c.scene, *volume, blocks, c.camera(), c.settings());
                    runCpuSideBySide(c, name, ref, rows);
                    runGpuSideBySide(c, name, gl, budgetMiB, ref, rows);
                }
    }
    for (const BenchRow& r : rows)
        if (!(r.msMedian > 0) || !(r.psnrRef > 0))
            failures.append(QStringLiteral("projection %1 %2 %3: no valid frame").arg(r.scene, r.renderer, r.variant));
    return rows;
}

} // namespace fovea::bench
