// Issue 36's movie measurement through `fovea` processes, as a user runs
// them: the frames a second of `fovea movie SCENE --orbit N` (MP4 and
// Multi-frame DICOM; a CPU render per frame at full quality, then the
// encode) against `fovea render SCENE --frames N`'s median frame time in
// the CPU mode, interleaved run by run, medians.
//   bench_movie [--scene tests/bench/scenes/paper.json] [--frames 36] [--runs 3] [--out movie.csv]
// The scene is rendered in the CPU mode (what a movie frame is); its
// volume should be a phantom or a folder the user has. The DICOM form needs a
// DICOM series, so it runs only when the scene's volume is one.
#include "Median.h"

#include <QCommandLineParser>
#include <QCoreApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QTextStream>
#include <cstdio>
#include <map>
#include <vector>

using namespace fovea;

namespace {

struct Run {
    bool ok = false;
    double ms = 0;
    QByteArray out, err;
};

Run runFovea(const QStringList& args) {
    QProcess p;
    QElapsedTimer t;
    t.start();
    p.start(FOVEA_BINARY, args);
    Run r;
    r.ok =
        p.waitForFinished(1800000) && p.exitStatus() == QProcess::NormalExit && p.exitCode() == 0;
    r.ms = double(t.nsecsElapsed()) * 1e-6;
    r.out = p.readAllStandardOutput();
    r.err = p.readAllStandardError().right(400);
    return r;
}

} // namespace

int main(int argc, char** argv) {
    QCoreApplication app(argc, argv);
    QCommandLineParser parser;
    parser.addHelpOption();
    parser.addOptions({{"scene", "The scene.", "FILE",
                        QString(FOVEA_SOURCE_DIR) + "/tests/bench/scenes/paper.json"},
                       {"frames", "Frames of the orbit.", "N", "36"},
                       {"runs", "Runs of each contender (interleaved).", "N", "3"},
                       {"out", "CSV of every run.", "FILE", "movie.csv"}});
    parser.process(app);
    const int frames = std::max(2, parser.value("frames").toInt());
    const int runs = std::max(1, parser.value("runs").toInt());
    QFile sceneFile(parser.value("scene"));
    if (!sceneFile.open(QIODevice::ReadOnly)) {
        std::fprintf(stderr, "bench_movie: cannot read %s\n", qPrintable(sceneFile.fileName()));
        return 1;
    }
    QJsonObject scene = QJsonDocument::fromJson(sceneFile.readAll()).object();
    scene["mode"] = "cpu";
    const QString volume = scene["volume"].toString();
    if (!volume.startsWith("phantom:") && QDir::isRelativePath(volume))
        scene["volume"] = QFileInfo(sceneFile).absoluteDir().filePath(volume);
    QTemporaryDir work;
    const QString scenePath = work.filePath("scene.json");
    QFile out(scenePath);
    if (!out.open(QIODevice::WriteOnly) || out.write(QJsonDocument(scene).toJson()) < 0)
        return 1;
    out.close();
    const bool dicom = !scene["volume"].toString().startsWith("phantom:");

    QFile csv(parser.value("out"));
    if (!csv.open(QIODevice::WriteOnly | QIODevice::Text))
        return 1;
    QTextStream table(&csv);
    table << "run,contender,ms_per_frame\n";
    std::map<QString, std::vector<double>> perFrame;
    auto record = [&](int run, const QString& name, double ms) {
        perFrame[name].push_back(ms);
        table << run << ',' << name << ',' << ms << '\n';
        std::fprintf(stderr, "bench_movie: run %d %s %.1f ms a frame\n", run, qPrintable(name), ms);
    };
    for (int run = 0; run < runs; ++run) {
        const Run render = runFovea({"render", scenePath, "--frames", QString::number(frames),
                                     "--json", "--out", work.filePath("still.png")});
        if (!render.ok) {
            std::fprintf(stderr, "bench_movie: fovea render failed: %s\n", render.err.constData());
            return 1;
        }
        record(run, "render", QJsonDocument::fromJson(render.out).object()["ms_total"].toDouble());
        for (const QString& kind : dicom ? QStringList{"mp4", "dcm"} : QStringList{"mp4"}) {
            const QString file = work.filePath("orbit." + kind);
            QFile::remove(file);
            const Run movie =
                runFovea({"movie", scenePath, "--orbit", QString::number(frames), "--out", file});
            if (!movie.ok) {
                std::fprintf(stderr, "bench_movie: fovea movie failed: %s\n",
                             movie.err.constData());
                return 1;
            }
            record(run, "movie-" + kind, movie.ms / frames);
        }
    }
    const double renderMs = median(perFrame["render"]), mp4Ms = median(perFrame["movie-mp4"]);
    QJsonObject result{{"frames", frames},
                       {"runs", runs},
                       {"viewport", QString("%1x%2")
                                        .arg(scene["viewport"].toArray().at(0).toInt())
                                        .arg(scene["viewport"].toArray().at(1).toInt())},
                       {"render_ms_per_frame", renderMs},
                       {"movie_mp4_ms_per_frame", mp4Ms},
                       {"movie_mp4_fps", 1000.0 / mp4Ms},
                       {"movie_over_render", mp4Ms / renderMs}};
    if (dicom)
        result["movie_dcm_ms_per_frame"] = median(perFrame["movie-dcm"]);
    std::printf("%s\n", QJsonDocument(result).toJson(QJsonDocument::Compact).constData());
    return 0;
}
