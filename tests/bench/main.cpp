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
#include "JitterSuite.h"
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

// The suite's CSV; tests/bench/plots.py draws its plots at the end.
void writeResults(const std::vector<BenchRow>& rows, const QString& outDir, const char* csvName, QStringList& written,
                  QStringList& failures) {
    const QString csv = QDir(outDir).filePath(QLatin1String(csvName));
    if (writeCsv(csv, rows))
        written.append(QLatin1String(csvName));
    else
        failures.append("cannot write " + csv);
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
                   "frame (issue 15), shading (issue 14), classification (issue 19), context (issue 18), slices (issue 16), projection (issue 33), cut (issue 34), jitter (issue 35).",
         "names", "cpu,gpu,hybrid,oversampling,frame,shading,classification,context,slices,projection,cut,jitter"},
        {"slice-volume", "Volume the slices suite pages through.", "spec", "phantom:vhf"},
        {"slice-size", "Side of the slices suite's square view, pixels.", "N", "512"},
        {"context-scenes", "Scenes for the context suite.", "names", "paper-vhf,paper"},
        {"shading-scenes", "Scenes for the shading suite.", "names", "paper,angio"},
        {"classification-scenes", "Scenes for the classification suite.", "names", "steep,paper,angio"},
        {"projection-scenes", "Scenes for the projection suite.", "names", "paper,angio,paper-vhf"},
        {"cut-scenes", "Scenes for the cut suite.", "names", "paper,angio,paper-vhf"},
        {"jitter-scenes", "Scenes for the jitter suite.", "names",
         "paper,angio,steep,paper-vhf,oblique,oblique-shaded,oblique-preintegrated"},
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

    QStringList failures, written;
    const QStringList suites = parser.value("suites").split(',', Qt::SkipEmptyParts);
    // The tiny phantom (512 KiB) needs budgets below its size to shrink.
    const std::vector<double> budgets = smoke ? std::vector<double>{0.1, 1} : parseNumbers(parser.value("budgets"));
    try {
        if (suites.contains("cpu"))
            writeResults(runCpuSuite(options, failures), outDir, "cpu.csv", written, failures);
        BenchOptions gpu = options; // the gpu and hybrid suites' scenes
        if (!smoke) {
            gpu.scenes.clear();
            for (const QString& n : parser.value("gpu-scenes").split(',', Qt::SkipEmptyParts))
                gpu.scenes.append(QDir(sceneDir).filePath(n + ".json"));
        }
        if (suites.contains("gpu"))
            writeResults(runGpuSuite(gpu, budgets, failures), outDir, "gpu.csv", written, failures);
        if (suites.contains("hybrid")) {
            const QString areaList = smoke ? QStringLiteral("0,0.1,1") : parser.value("roi-areas");
            std::vector<double> areas;
            for (const QString& a : areaList.split(',', Qt::SkipEmptyParts))
                areas.push_back(std::clamp(a.toDouble(), 0.0, 1.0));
            writeResults(runHybridSuite(gpu, budgets, areas, failures), outDir, "hybrid.csv", written, failures);
        }
        if (suites.contains("frame")) {
            std::vector<double> areas;
            for (const QString& a : (smoke ? QStringLiteral("0.1,0.5") : parser.value("frame-roi-areas")).split(',', Qt::SkipEmptyParts))
                areas.push_back(std::clamp(a.toDouble(), 0.0, 1.0));
            const double drag = smoke ? 0.5 : std::clamp(parser.value("drag-seconds").toDouble(), 0.5, 60.0);
            writeResults(runFrameSuite(gpu, budgets.front(), areas, outDir, drag, parser.isSet("drag-only"), failures),
                         outDir, "frame.csv", written, failures);
            if (!parser.isSet("drag-only"))
                written.append(QStringLiteral("refinement.csv"));
        }
        if (suites.contains("shading")) {
            BenchOptions local = options;
            if (!smoke) {
                local.scenes.clear();
                for (const QString& n : parser.value("shading-scenes").split(',', Qt::SkipEmptyParts))
                    local.scenes.append(QDir(sceneDir).filePath(n + ".json"));
            }
            const std::vector<BenchRow> rows = runShadingSuite(local, budgets.front(), failures);
            writeResults(rows, outDir, "shading.csv", written, failures);
        }
        if (suites.contains("classification")) {
            BenchOptions local = options;
            if (!smoke) {
                local.scenes.clear();
                for (const QString& n : parser.value("classification-scenes").split(',', Qt::SkipEmptyParts))
                    local.scenes.append(QDir(sceneDir).filePath(n + ".json"));
            }
            const std::vector<BenchRow> rows = runClassificationSuite(local, budgets.front(), failures);
            writeResults(rows, outDir, "classification.csv", written, failures);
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
            writeResults(rows, outDir, "projection.csv", written, failures);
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
            writeResults(rows, outDir, "cut.csv", written, failures);
        }
        if (suites.contains("jitter")) {
            BenchOptions local = options;
            if (!smoke) {
                local.scenes.clear();
                for (const QString& n : parser.value("jitter-scenes").split(',', Qt::SkipEmptyParts))
                    local.scenes.append(QDir(sceneDir).filePath(n + ".json"));
            }
            writeResults(runJitterSuite(local, budgets.front(), outDir, failures), outDir, "jitter.csv", written, failures);
        }
        if (suites.contains("context")) {
            BenchOptions local = options;
            if (!smoke) {
                local.scenes.clear();
                for (const QString& n : parser.value("context-scenes").split(',', Qt::SkipEmptyParts))
                    local.scenes.append(QDir(sceneDir).filePath(n + ".json"));
            }
            const std::vector<BenchRow> rows = runContextSuite(local, budgets.front(), failures);
            writeResults(rows, outDir, "context.csv", written, failures);
        }
        if (suites.contains("slices")) {
            const QString spec = smoke ? QStringLiteral("phantom:tiny") : parser.value("slice-volume");
            const int side = smoke ? 96 : std::max(16, parser.value("slice-size").toInt());
            const std::vector<BenchRow> rows = runSliceSuite(spec, side, 60.0, failures);
            writeResults(rows, outDir, "slices.csv", written, failures); // a table, no plot
        }
        if (suites.contains("oversampling")) {
            BenchOptions local = options;
            if (!smoke) {
                local.scenes.clear();
                for (const QString& n : parser.value("oversampling-scenes").split(',', Qt::SkipEmptyParts))
                    local.scenes.append(QDir(sceneDir).filePath(n + ".json"));
            }
            const std::vector<BenchRow> rows = runOversamplingSuite(local, failures);
            writeResults(rows, outDir, "oversampling.csv", written, failures);
        }
    } catch (const std::exception& e) {
        failures.append(QStringLiteral("the benchmark stopped: %1").arg(QString::fromUtf8(e.what())));
    }
    if (!written.isEmpty())
        if (const QString error = drawPlots(outDir, written); !error.isEmpty())
            failures.append(error);
    std::printf("results: %s\n", qPrintable(QDir(outDir).absolutePath()));
    for (const QString& f : failures)
        std::fprintf(stderr, "FAIL: %s\n", qPrintable(f));
    return failures.isEmpty() ? 0 : 1;
}
