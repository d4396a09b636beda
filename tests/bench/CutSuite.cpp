#include "CutSuite.h"

#include "BenchCommon.h"
#include "SideBySide.h"


namespace fovea::bench {
namespace {

// Cut away the front (anterior) two fifths and a sixth at either side, and
// an oblique plane through the middle keeping the back, top and left.
CropBox frontCropped(const Volume& v) {
    double b[6];
    v.bounds(b);
    CropBox box{{b[0], b[2], b[4]}, {b[1], b[3], b[5]}};
    const double width = b[1] - b[0];
    box.lo.x += width / 6;
    box.hi.x -= width / 6;
    box.lo.y += 0.4 * (b[3] - b[2]);
    return box;
}

CutPlane obliqueClip(const Volume& v) {
    double b[6];
    v.bounds(b);
    return {{(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2}, normalized(Vec3{0.3, 0.8, 0.5})};
}

} // namespace

std::vector<BenchRow> runCutSuite(const BenchOptions& options, double budgetMiB, QStringList& failures) {
    std::vector<BenchRow> rows;
    OffscreenGl gl;
    for (const QString& file : options.scenes) {
        auto [name, scene, volume] = loadBenchScene(file);
        const MinMaxBlocks blocks(*volume);
        std::vector<std::pair<QString, Cuts>> variants(4);
        variants[0].first = "whole";
        variants[1] = {"crop", Cuts{frontCropped(*volume), {}}};
        variants[2] = {"clip", Cuts{std::nullopt, {obliqueClip(*volume)}}};
        variants[3] = {"crop+clip", Cuts{frontCropped(*volume), {obliqueClip(*volume)}}};
        for (QSize size : options.sizes)
            for (const auto& [variant, cuts] : variants) {
                SideBySideCase c{"cut", QStringLiteral("%1 %2").arg(name, variant), scene, volume, &blocks, &options};
                c.scene.viewportWidth = size.width();
                c.scene.viewportHeight = size.height();
                c.scene.cuts = cuts;
                runSideBySide(c, name, gl, budgetMiB, rows);
            }
    }
    flagInvalidFrames("cut", rows, failures);
    return rows;
}

} // namespace fovea::bench
