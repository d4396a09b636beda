#include "ProjectionSuite.h"

#include "BenchCommon.h"
#include "SideBySide.h"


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
                    runSideBySide(c, name, gl, budgetMiB, rows);
                }
    }
    flagInvalidFrames("projection", rows, failures);
    return rows;
}

} // namespace fovea::bench
