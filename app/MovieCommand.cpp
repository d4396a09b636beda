// `fovea movie SCENE.json --orbit N --out FILE.mp4|FILE.dcm`: the scene's
// view turned once around the view-up through the focal point in N frames,
// each rendered offline at full quality (renderForExport), written as an
// MP4 or a Multi-frame True Color Secondary Capture (DESIGN.md, "Export").
#include "Camera.h"
#include "CommandLine.h"
#include "Commands.h"
#include "CpuSceneRenderer.h"
#include "ExportFile.h"
#include "ExportRenderer.h"
#include "MemoryBudget.h"
#include "Scene.h"
#include "VolumeLoader.h"

#include <QCommandLineParser>
#include <QFileInfo>
#include <QJsonDocument>
#include <QJsonObject>
#include <cstdio>
#include <vector>

namespace fovea {
namespace {

constexpr int MaxFrames = 3600;

// A whole number from `lo` to `hi`, or none (the error printed).
std::optional<int> wholeOption(const QCommandLineParser& parser, const char* name, int lo, int hi) {
    bool ok = false;
    const int v = parser.value(name).toInt(&ok);
    if (ok && v >= lo && v <= hi)
        return v;
    printError(
        "movie",
        QStringLiteral("--%1 must be a whole number from %2 to %3").arg(name).arg(lo).arg(hi));
    return std::nullopt;
}

} // namespace

int runMovieCommand(const QStringList& args) {
    QCommandLineParser parser;
    parser.setApplicationDescription("Render an orbit of a scene at full quality as a movie.");
    parser.addPositionalArgument("scene", "The scene file.", "SCENE.json");
    parser.addOptions({
        {"orbit", "One turn around the view-up in N frames.", "N"},
        {"keyframes", "Interpolate between scenes (not yet available).", "A.json,B.json"},
        {"out",
         "FILE.mp4 (H.264, by ffmpeg) or FILE.dcm (Multi-frame Secondary Capture, for a DICOM "
         "series).",
         "FILE"},
        {"fps", "Frames a second.", "N", "25"},
        {"rays", "Rays per pixel: 1, 4 or 16.", "N", "1"},
        {"scale", "The viewport's pixels times this a side: 1, 2 or 4.", "N", "1"},
        {"json", "Print a JSON report on stdout."},
    });
    if (const int code = parseSubcommand(parser, "movie", args, 1); code >= 0)
        return code;
    if (parser.isSet("keyframes")) {
        printError("movie", "--keyframes has not landed yet; --orbit N renders a turn");
        return ExitNotAvailable;
    }
    if (!parser.isSet("orbit") || !parser.isSet("out")) {
        printError("movie", "--orbit N and --out FILE.mp4|FILE.dcm are required");
        return ExitUsage;
    }
    const auto frames = wholeOption(parser, "orbit", 2, MaxFrames);
    const auto fps = wholeOption(parser, "fps", 1, 120);
    const auto rays = wholeOption(parser, "rays", 1, 16);
    const auto scale = wholeOption(parser, "scale", 1, 4);
    if (!frames || !fps || !rays || !scale)
        return ExitUsage;
    if (*rays != 1 && *rays != 4 && *rays != 16) {
        printError("movie", "--rays is 1, 4 or 16");
        return ExitUsage;
    }
    const QString out = parser.value("out");
    try {
        const Scene scene = Scene::load(parser.positionalArguments().first());
        LoadOptions load;
        load.seriesUid = scene.series;
        applyMemoryBudget(scene.memoryBudgetMiB);
        const LoadedVolume loaded = loadVolume(scene.volume, load);
        checkSceneForVolume(scene, *loaded.volume);
        const int w = scene.viewportWidth * *scale, h = scene.viewportHeight * *scale;
        MemoryPlan("a movie of " + std::to_string(*frames) + " frames")
            .add(*frames, int64_t(w) * h * 4, "frames")
            .add(*frames, int64_t(w) * h * 3, "their pixels for the file")
            .check();
        if (isDicomPath(out) &&
            loaded.slicePaths.isEmpty()) { // said before the frames are rendered
            printError("movie",
                       writeMovie({QImage(1, 1, QImage::Format_RGB888)}, *fps, out, scene, loaded));
            return ExitBadInput;
        }
        const Camera start = sceneCamera(scene, *loaded.volume);
        std::vector<QImage> images;
        for (int i = 0; i < *frames; ++i) {
            Scene turned = scene;
            turned.camera = start;
            azimuth(*turned.camera, 360.0 * i / *frames);
            images.push_back(renderForExport(turned, loaded.volume, {*scale, *rays}));
            std::fprintf(stderr, "\rfovea movie: frame %d of %d", i + 1, *frames);
            std::fflush(stderr);
        }
        std::fprintf(stderr, "\n");
        if (const QString error = writeMovie(images, *fps, out, scene, loaded); !error.isEmpty()) {
            printError("movie", error);
            return ExitBadInput;
        }
        if (parser.isSet("json"))
            std::printf("%s\n",
                        QJsonDocument(QJsonObject{{"frames", *frames},
                                                  {"width", w},
                                                  {"height", h},
                                                  {"fps", *fps},
                                                  {"out", QFileInfo(out).absoluteFilePath()}})
                            .toJson(QJsonDocument::Compact)
                            .constData());
        return ExitOk;
    } catch (const SceneError& e) {
        printError("movie", e.what());
    } catch (const InputError& e) {
        printError("movie", e.what());
    }
    return ExitBadInput;
}

} // namespace fovea
