// The benchmark harness: Fovea against VTK's mappers on DESIGN.md's scenes,
// interleaved, with errors against the reference. Not part of the test
// suite, except `--smoke`, which runs every path on the tiny phantom.
#include "BenchReport.h"
#include "CpuSuite.h"
#include "FrameSuite.h"
#include "GpuSuite.h"
#include "HybridSuite.h"
#include "OversamplingSuite.h"
#include "ShadingSuite.h"
#include "ClassificationSuite.h"
#include "ContextSuite.h"
#include "SliceSuite.h"
#include "ProjectionSuite.h"
#include "CutSuite.h"
#include "VolumeView.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QSize>

#include <cstdio>
#include <map>

using namespace fovea::bench;

namespace {

std::vector<double> parseNumbers(const QString& text) {
    std::vector<double> numbers;
    for (const QString& s : text.split(',', Qt::SkipEmptyParts))
        if (const double v = s.toDouble(); v > 0)
            numbers.push_back(v);
    return numbers;
}

std::vector<QSize> parseSizes(const QString& text) {
    std::vector<QSize> sizes;
    for (const QString& s : text.split(',', Qt::SkipEmptyParts)) {
        const QStringList wh = s.split('x');
        if (wh.size() == 2 && wh[0].toInt() > 0 && wh[1].toInt() > 0)
            sizes.emplace_back(wh[0].toInt(), wh[1].toInt());
    }
    return sizes;
}

void writeCpuResults(const std::vector<BenchRow>& rows, const QString& outDir, QStringList& failures) {
    std::vector<BenchRow> timing, quality;
    for (const BenchRow& r : rows)
        (r.variant == "oversampling" ? quality : timing).push_back(r);
    const QString csv = QDir(outDir).filePath("cpu.csv");
    if (!writeCsv(csv, rows))
        failures.append("cannot write " + csv);
    if (!writeTimingPlot(QDir(outDir).filePath("cpu-timing.png"), "CPU pass vs vtkFixedPointVolumeRayCastMapper", timing))
        failures.append("cannot write the timing plot");
    if (!quality.empty() &&
        !writeQualityPlot(QDir(outDir).filePath("cpu-oversampling.png"), "Oversampling: ms against PSNR", quality))
        failures.append("cannot write the oversampling plot");
}

void writeGpuResults(const std::vector<BenchRow>& rows, const QString& outDir, QStringList& failures) {
    const QString csv = QDir(outDir).filePath("gpu.csv");
    if (!writeCsv(csv, rows))
        failures.append("cannot write " + csv);
    if (!writeTimingPlot(QDir(outDir).filePath("gpu-timing.png"), "Context pass vs vtkGPUVolumeRayCastMapper", rows))
        failures.append("cannot write the gpu timing plot");
    if (!writeScalePlot(QDir(outDir).filePath("gpu-context-error.png"), "Context error against the downsampling factor", rows))
        failures.append("cannot write the context error plot");
}

void writeHybridResults(const std::vector<BenchRow>& rows, const QString& outDir, QStringList& failures) {
    const QString csv = QDir(outDir).filePath("hybrid.csv");
    if (!writeCsv(csv, rows))
        failures.append("cannot write " + csv);
    std::map<QString, std::vector<BenchRow>> groups;
    for (const BenchRow& r : rows)
        groups[QStringLiteral("hybrid-%1-%2x%3-%4MiB").arg(r.scene).arg(r.width).arg(r.height).arg(r.budgetMiB)].push_back(r);
    for (const auto& [name, group] : groups)
        if (!writeRoiSweepPlot(QDir(outDir).filePath(name + ".png"), "Frame time against ROI area: " + name, group))
            failures.append("cannot write the plot " + name);
}

} // namespace

int main(int argc, char** argv) {
    fovea::setDefaultSurfaceFormat(); // the frame suite's workstation window
    QApplication app(argc, argv);
    QCommandLineParser parser;
    parser.setApplicationDescription("Fovea benchmark harness");
    parser.addHelpOption();
    const QString sceneDir = QStringLiteral(FOVEA_SOURCE_DIR "/tests/bench/scenes");
    parser.addOptions({
        {"smoke", "Run every path on the tiny phantom in seconds."},
        {"scenes", "Comma-separated scene names from tests/bench/scenes.", "names", "paper,angio"},
        {"sizes", "Comma-separated window sizes.", "WxH,...", "720x380,1440x760"},
        {"frames", "Interleaved frames per configuration (median).", "N", "5"},
        {"threads", "Render threads for Fovea and VTK.", "N", "2"},
        {"out", "Folder for CSV and PNG results.", "DIR", "bench-results"},
        {"cache", "Folder for cached reference images.", "DIR", ""},
        {"no-oversampling", "Skip the oversampling sweep."},
        {"reference-step", "Reference step divisor (dt / N).", "N", QString::number(BenchOptions{}.referenceStepDivisor)},
        {"reference-rays", "Reference rays per pixel.", "N", QString::number(BenchOptions{}.referenceRays)},
        {"suites", "Comma-separated suites: cpu (issue 4), gpu (issue 5), hybrid (issue 6), oversampling (issue 7), "
                   "frame (issue 15), shading (issue 14), classification (issue 19), context (issue 18), slices (issue 16), projection (issue 33), cut (issue 34).",
         "names", "cpu,gpu,hybrid,oversampling,frame,shading,classification,context,slices,projection,cut"},
        {"slice-volume", "Volume the slices suite pages through.", "spec", "phantom:vhf"},
        {"slice-size", "Side of the slices suite's square view, pixels.", "N", "512"},
        {"context-scenes", "Scenes for the context suite.", "names", "paper-vhf,paper"},
        {"shading-scenes", "Scenes for the shading suite.", "names", "paper,angio"},
        {"classification-scenes", "Scenes for the classification suite.", "names", "steep,paper,angio"},
        {"projection-scenes", "Scenes for the projection suite.", "names", "paper,angio,paper-vhf"},
        {"cut-scenes", "Scenes for the cut suite.", "names", "paper,angio,paper-vhf"},
        {"frame-roi-areas", "ROI areas for the frame suite's serial-vs-concurrent sweep.", "f,...", "0.05,0.1,0.25,0.5"},
        {"drag-seconds", "Length of each rotate drag of the frame suite.", "S", "3"},
        {"drag-only", "Run only the frame suite's drag."},
        {"oversampling-scenes", "Scenes for the oversampling suite.", "names", "angio"},
        {"gpu-scenes", "Scenes for the gpu and hybrid suites.", "names", "paper,paper-vhf"},
        {"budgets", "VRAM budgets for the gpu and hybrid suites.", "MiB,...", "256,512"},
        {"roi-areas", "ROI areas for the hybrid suite, fractions of the view.", "f,...", "0,0.05,0.1,0.25,0.5,0.75,1"},
    });
    parser.process(app);

    BenchOptions options;
    const bool smoke = parser.isSet("smoke");
    const QStringList names = smoke ? QStringList{"smoke"} : parser.value("scenes").split(',', Qt::SkipEmptyParts);
    for (const QString& n : names)
        options.scenes.append(QDir(sceneDir).filePath(n + ".json"));
    // Two sizes: every suite then also walks from one view size to the next.
    options.sizes = parseSizes(smoke ? QStringLiteral("96x64,80x48") : parser.value("sizes"));
    options.frames = smoke ? 2 : std::max(1, parser.value("frames").toInt());
    options.threads = std::max(1, parser.value("threads").toInt());
    options.referenceStepDivisor = std::max(1, parser.value("reference-step").toInt());
    options.referenceRays = std::max(1, parser.value("reference-rays").toInt());
    options.oversampling = !parser.isSet("no-oversampling");
    const QString outDir = parser.value("out");
    QDir().mkpath(outDir);
    options.cacheDir = parser.value("cache").isEmpty() ? QDir(outDir).filePath("reference-cache") : parser.value("cache");

    QStringList failures;
    const QStringList suites = parser.value("suites").split(',', Qt::SkipEmptyParts);
    // The tiny phantom (512 KiB) needs budgets below its size to shrink.
    const std::vector<double> budgets = smoke ? std::vector<double>{0.1, 1} : parseNumbers(parser.value("budgets"));
    try {
        if (suites.contains("cpu"))
            writeCpuResults(runCpuSuite(options, failures), outDir, failures);
        BenchOptions gpu = options; // the gpu and hybrid suites' scenes
        if (!smoke) {
            gpu.scenes.clear();
            for (const QString& n : parser.value("gpu-scenes").split(',', Qt::SkipEmptyParts))
                gpu.scenes.append(QDir(sceneDir).filePath(n + ".json"));
        }
        if (suites.contains("gpu"))
            writeGpuResults(runGpuSuite(gpu, budgets, failures), outDir, failures);
        if (suites.contains("hybrid")) {
            const QString areaList = smoke ? QStringLiteral("0,0.1,1") : parser.value("roi-areas");
            std::vector<double> areas;
            for (const QString& a : areaList.split(',', Qt::SkipEmptyParts))
                areas.push_back(std::clamp(a.toDouble(), 0.0, 1.0));
            writeHybridResults(runHybridSuite(gpu, budgets, areas, failures), outDir, failures);
        }
        if (suites.contains("frame")) {
            std::vector<double> areas;
            for (const QString& a : (smoke ? QStringLiteral("0.1,0.5") : parser.value("frame-roi-areas")).split(',', Qt::SkipEmptyParts))
                areas.push_back(std::clamp(a.toDouble(), 0.0, 1.0));
            const double drag = smoke ? 0.5 : std::clamp(parser.value("drag-seconds").toDouble(), 0.5, 60.0);
            const std::vector<BenchRow> rows = runFrameSuite(gpu, budgets.front(), areas, outDir, drag, parser.isSet("drag-only"), failures);
            if (!writeCsv(QDir(outDir).filePath("frame.csv"), rows))
                failures.append("cannot write frame.csv");
            std::map<QString, std::vector<BenchRow>> groups;
            for (const BenchRow& r : rows)
                if (r.variant == "camera-moved")
                    groups[QStringLiteral("frame-%1-%2x%3").arg(r.scene).arg(r.width).arg(r.height)].push_back(r);
            for (const auto& [name, group] : groups)
                if (!writeRoiSweepPlot(QDir(outDir).filePath(name + ".png"), "Serial vs concurrent passes: " + name, group))
                    failures.append("cannot write the plot " + name);
        }
        if (suites.contains("shading")) {
            BenchOptions local = options;
            if (!smoke) {
                local.scenes.clear();
                for (const QString& n : parser.value("shading-scenes").split(',', Qt::SkipEmptyParts))
                    local.scenes.append(QDir(sceneDir).filePath(n + ".json"));
            }
            const std::vector<BenchRow> rows = runShadingSuite(local, budgets.front(), failures);
            if (!writeCsv(QDir(outDir).filePath("shading.csv"), rows))
                failures.append("cannot write shading.csv");
            if (!writeTimingPlot(QDir(outDir).filePath("shading-timing.png"),
                                 "Shading on and off: Fovea against VTK's mappers with SetShade(1)", rows))
                failures.append("cannot write the shading timing plot");
        }
        if (suites.contains("classification")) {
            BenchOptions local = options;
            if (!smoke) {
                local.scenes.clear();
                for (const QString& n : parser.value("classification-scenes").split(',', Qt::SkipEmptyParts))
                    local.scenes.append(QDir(sceneDir).filePath(n + ".json"));
            }
            const std::vector<BenchRow> rows = runClassificationSuite(local, budgets.front(), failures);
            if (!writeCsv(QDir(outDir).filePath("classification.csv"), rows))
                failures.append("cannot write classification.csv");
            std::map<QString, std::vector<BenchRow>> perScene; // the CPU pass's sweep, a plot per scene
            for (const BenchRow& r : rows)
                if (r.renderer == "fovea-cpu" && (r.variant == "post" || r.variant == "preintegrated"))
                    perScene[r.scene].push_back(r);
            for (const auto& [scene, group] : perScene)
                if (!writeQualityPlot(QDir(outDir).filePath("classification-" + scene + ".png"),
                                      "Pre-integrated and post-classified CPU pass: " + scene, group))
                    failures.append("cannot write the classification plot of " + scene);
        }
        if (suites.contains("projection")) {
            BenchOptions local = options;
            if (!smoke) {
                local.scenes.clear();
                for (const QString& n : parser.value("projection-scenes").split(',', Qt::SkipEmptyParts))
                    local.scenes.append(QDir(sceneDir).filePath(n + ".json"));
                // Benchmark scenes' reference (DESIGN.md): dt / 4, 4 rays per pixel.
                local.referenceStepDivisor = 4;
                local.referenceRays = 4;
            }
            const std::vector<BenchRow> rows = runProjectionSuite(local, budgets.front(), failures);
            if (!writeCsv(QDir(outDir).filePath("projection.csv"), rows))
                failures.append("cannot write projection.csv");
            if (!writeTimingPlot(QDir(outDir).filePath("projection-timing.png"),
                                 "MIP, MinIP and mean: Fovea against VTK's mappers in the same mode", rows))
                failures.append("cannot write the projection timing plot");
        }
        if (suites.contains("cut")) {
            BenchOptions local = options;
            if (!smoke) {
                local.scenes.clear();
                for (const QString& n : parser.value("cut-scenes").split(',', Qt::SkipEmptyParts))
                    local.scenes.append(QDir(sceneDir).filePath(n + ".json"));
                local.referenceStepDivisor = 4; // benchmark scenes' reference, as above
                local.referenceRays = 4;
            }
            const std::vector<BenchRow> rows = runCutSuite(local, budgets.front(), failures);
            if (!writeCsv(QDir(outDir).filePath("cut.csv"), rows))
                failures.append("cannot write cut.csv");
            if (!writeTimingPlot(QDir(outDir).filePath("cut-timing.png"),
                                 "Crop box and clip plane: Fovea against VTK's mappers with the same cuts", rows))
                failures.append("cannot write the cut timing plot");
        }
        if (suites.contains("context")) {
            BenchOptions local = options;
            if (!smoke) {
                local.scenes.clear();
                for (const QString& n : parser.value("context-scenes").split(',', Qt::SkipEmptyParts))
                    local.scenes.append(QDir(sceneDir).filePath(n + ".json"));
            }
            const std::vector<BenchRow> rows = runContextSuite(local, budgets.front(), failures);
            if (!writeCsv(QDir(outDir).filePath("context.csv"), rows))
                failures.append("cannot write context.csv");
            if (!writeTimingPlot(QDir(outDir).filePath("context-build.png"),
                                 "Building the context volume: Fovea's streamed filter against ITK's", rows))
                failures.append("cannot write the context plot");
        }
        if (suites.contains("slices")) {
            const QString spec = smoke ? QStringLiteral("phantom:tiny") : parser.value("slice-volume");
            const int side = smoke ? 96 : std::max(16, parser.value("slice-size").toInt());
            const std::vector<BenchRow> rows = runSliceSuite(spec, side, 60.0, failures);
            if (!writeCsv(QDir(outDir).filePath("slices.csv"), rows))
                failures.append("cannot write slices.csv");
        }
        if (suites.contains("oversampling")) {
            BenchOptions local = options;
            if (!smoke) {
                local.scenes.clear();
                for (const QString& n : parser.value("oversampling-scenes").split(',', Qt::SkipEmptyParts))
                    local.scenes.append(QDir(sceneDir).filePath(n + ".json"));
            }
            const std::vector<BenchRow> rows = runOversamplingSuite(local, failures);
            if (!writeCsv(QDir(outDir).filePath("oversampling.csv"), rows))
                failures.append("cannot write oversampling.csv");
            if (!writeQualityPlot(QDir(outDir).filePath("oversampling.png"), "Oversampling in a 10 % ROI and the whole view", rows))
                failures.append("cannot write the oversampling plot");
        }
    } catch (const std::exception& e) {
        failures.append(QStringLiteral("the benchmark stopped: %1").arg(QString::fromUtf8(e.what())));
    }
    std::printf("results: %s\n", qPrintable(QDir(outDir).absolutePath()));
    for (const QString& f : failures)
        std::fprintf(stderr, "FAIL: %s\n", qPrintable(f));
    return failures.isEmpty() ? 0 : 1;
}
