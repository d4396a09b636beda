// Issue 18's out-of-core measurements, through `fovea render` as a user runs
// it: each configuration is a process, its peak RSS from wait4.
//   - cold: the first open of a phantom beyond the memory budget, which
//     builds its volume cache file; warm: the next open, which maps it;
//   - the ROI frame time at 720x380 for a 10 % and a 25 % ROI against the
//     memory budget, beside the same ROIs with the volume in memory.
// Run under X (the hybrid mode's GL pass):
//   xvfb-run -a bench_outofcore [--size vhf|giant] [--budgets 64,128,...]
//       [--frames N] [--out DIR] [--cache DIR] [--no-memory]
// Writes DIR/outofcore-SIZE.csv; tests/bench/plots.py draws DIR/outofcore-SIZE.png.
#include "BenchReport.h"

#include <QCommandLineParser>
#include <QGuiApplication>
#include <QDir>
#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <cstdio>
#include <optional>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

using namespace fovea::bench;

namespace {

struct Run {
    bool ok = false;
    QJsonObject report;
    double peakMiB = 0;
};

// `fovea render SCENE --json`, its report and peak RSS.
Run render(const QString& scene, const QString& scratch, int frames) {
    const QString json = scratch + "/report.json";
    const pid_t pid = ::fork();
    if (pid == 0) {
        if (!std::freopen(json.toLocal8Bit().constData(), "w", stdout))
            ::_exit(126);
        const QByteArray sceneArg = scene.toLocal8Bit(),
                         png = (scratch + "/frame.png").toLocal8Bit(),
                         framesArg = QByteArray::number(frames);
        ::execl(FOVEA_BINARY, FOVEA_BINARY, "render", sceneArg.constData(), "--json", "--frames",
                framesArg.constData(), "--out", png.constData(), nullptr);
        ::_exit(127);
    }
    int status = 0;
    rusage usage{};
    ::wait4(pid, &status, 0, &usage);
    Run r;
    QFile f(json);
    r.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 && f.open(QIODevice::ReadOnly);
    if (r.ok)
        r.report = QJsonDocument::fromJson(f.readAll()).object();
    r.peakMiB = double(usage.ru_maxrss) / 1024.0;
    return r;
}

// A centred ROI of `fraction` of a 720x380 view, with the view's aspect.
QString roiOf(double fraction) {
    const int w = int(std::lround(720 * std::sqrt(fraction))),
              h = int(std::lround(380 * std::sqrt(fraction)));
    return QString("[%1, %2, %3, %4]").arg((720 - w) / 2).arg((380 - h) / 2).arg(w).arg(h);
}

QString writeScene(const QString& folder, const QString& size, double roi,
                   std::optional<double> budgetMiB) {
    // vhf in paper-vhf's view; the giant one in the default view of its box.
    const QString camera = size == "vhf"
                               ? R"("camera": {"position": [0, 0, 1534.0], "focal_point": [0, 0, 0],
        "view_up": [0, 1, 0]}, "sample_distance": 1.73,)"
                               : QString();
    const QString budget =
        budgetMiB ? QString(R"("memory_budget_mib": %1,)").arg(*budgetMiB) : QString();
    const QString path = folder + "/scene.json";
    QFile f(path);
    if (!f.open(QIODevice::WriteOnly))
        return {};
    f.write(QString(R"({"volume": "phantom:%1", "viewport": [720, 380], "mode": "hybrid",
        "vram_budget_mib": 256, %2 %3 "roi": %4, "tf": {"window": {"level": 50, "width": 350}}})")
                .arg(size, camera, budget, roiOf(roi))
                .toUtf8());
    return path;
}

struct Row {
    QString phase;
    double budgetMiB = 0, roi = 0;
    Run run;
};

} // namespace

int main(int argc, char** argv) {
    QGuiApplication app(argc, argv); // the plot draws text
    QCommandLineParser parser;
    parser.addHelpOption();
    parser.addOptions(
        {{"size", "Phantom: vhf or giant.", "NAME", "vhf"},
         {"budgets", "Memory budgets of the sweep, MiB.", "LIST", "64,128,256,512,768"},
         {"frames", "Frames per process (the report's medians).", "N", "9"},
         {"out", "Folder for the CSV and the plot.", "DIR", "."},
         {"cache", "Cache home to keep between runs (default: a temporary one).", "DIR"},
         {"no-memory", "Skip the in-memory runs (a volume larger than RAM)."}});
    parser.process(app);
    const QString size = parser.value("size");
    const int frames = std::max(1, parser.value("frames").toInt());
    QTemporaryDir scratch, cacheHome;
    const QString cache = parser.isSet("cache") ? parser.value("cache") : cacheHome.path();
    qputenv("XDG_CACHE_HOME", cache.toLocal8Bit()); // the children's volume cache
    std::vector<Row> rows;
    auto measure = [&](const QString& phase, double roi, std::optional<double> budget) {
        const Run r = render(writeScene(scratch.path(), size, roi, budget), scratch.path(), frames);
        rows.push_back({phase, budget.value_or(0), roi, r});
        std::printf("%-6s budget %6.0f MiB, ROI %2.0f %%: %s, prepare %.0f ms, ROI %.1f ms, "
                    "context %.1f ms, "
                    "peak RSS %.0f MiB\n",
                    qPrintable(phase), budget.value_or(0), roi * 100,
                    r.ok ? qPrintable(r.report["volume_cache"].toString()) : "FAILED",
                    r.report["ms_prepare"].toDouble(), r.report["ms_roi"].toDouble(),
                    r.report["ms_context"].toDouble(), r.peakMiB);
        std::fflush(stdout);
    };
    const std::optional<double> defaultBudget; // the setting, else 25 % of RAM left free
    const std::optional<double> firstBudget =
        size == "giant" ? defaultBudget : std::optional<double>(256);
    measure("cold", 0.10, firstBudget);
    measure("warm", 0.10, firstBudget);
    measure("warm", 0.25, firstBudget);
    if (size != "giant")
        for (const QString& b : parser.value("budgets").split(','))
            for (double roi : {0.10, 0.25})
                measure("sweep", roi, b.toDouble());
    if (!parser.isSet("no-memory") && size != "giant")
        for (double roi : {0.10, 0.25})
            measure("memory", roi, 1e6); // a budget above the voxels: in memory

    const QString out = parser.value("out");
    QDir().mkpath(out);
    QFile csv(out + "/outofcore-" + size + ".csv");
    if (csv.open(QIODevice::WriteOnly)) {
        csv.write("size,phase,memory_budget_mib,roi_fraction,volume_cache,voxels_on_disk,ms_"
                  "prepare,ms_roi,"
                  "ms_context,ms_total,peak_rss_mib\n");
        for (const Row& r : rows) {
            const QJsonObject& o = r.run.report;
            csv.write(QString("%1,%2,%3,%4,%5,%6,%7,%8,%9,%10,%11\n")
                          .arg(size, r.phase)
                          .arg(r.budgetMiB, 0, 'f', 0)
                          .arg(r.roi, 0, 'f', 2)
                          .arg(r.run.ok ? o["volume_cache"].toString() : "failed")
                          .arg(o["voxels_on_disk"].toBool() ? 1 : 0)
                          .arg(o["ms_prepare"].toDouble(), 0, 'f', 0)
                          .arg(o["ms_roi"].toDouble(), 0, 'f', 2)
                          .arg(o["ms_context"].toDouble(), 0, 'f', 2)
                          .arg(o["ms_total"].toDouble(), 0, 'f', 2)
                          .arg(r.run.peakMiB, 0, 'f', 0)
                          .toUtf8());
        }
    }
    if (const QString error = drawPlots(out, {"outofcore-" + size + ".csv"}); !error.isEmpty()) {
        std::fprintf(stderr, "%s\n", qPrintable(error));
        return 1;
    }
    return 0;
}
