// `fovea movie SCENE.json --orbit N --out FILE.mp4|FILE.dcm|DIR`: the
// scene's view turned once around the view-up in N frames, or `--keyframes
// A.json B.json …` an animation between scenes (Keyframes.h), each frame
// rendered offline at full quality (renderMovieFrames), written as an MP4,
// a Multi-frame True Color Secondary Capture or a series of single-frame
// captures (DESIGN.md, "Export").
#include "Camera.h"
#include "CommandLine.h"
#include "Commands.h"
#include "CpuSceneRenderer.h"
#include "ExportFile.h"
#include "ExportRenderer.h"
#include "Keyframes.h"
#include "MemoryBudget.h"
#include "Scene.h"
#include "VolumeLoader.h"

#include <QCommandLineParser>
#include <QFileInfo>
#include <QJsonDocument>
#include <QJsonObject>
#include <cstdio>
#include <utility>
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

// The movie's scenes with their cameras, from the orbit or the keyframes;
// throws SceneError for keyframes that are not one animation.
std::vector<Scene> movieScenes(const QCommandLineParser& parser, int frames,
                               const LoadedVolume& loaded) {
    const QStringList files = parser.positionalArguments();
    std::vector<Scene> keys;
    for (const QString& file : files) {
        Scene key = Scene::load(file);
        key.camera = sceneCamera(key, *loaded.volume);
        keys.push_back(std::move(key));
    }
    if (!parser.isSet("keyframes"))
        return orbitScenes(keys.front(), frames);
    if (const QString why = keyframeMismatch(keys); !why.isEmpty())
        throw SceneError(why.toStdString());
    return keyframeScenes(keys, frames);
}

int runMovieCommand(const QStringList& args) {
    QCommandLineParser parser;
    parser.setApplicationDescription(
        "Render an orbit of a scene, or an animation between keyframe scenes, at full quality as "
        "a movie.");
    parser.addPositionalArgument("scenes", "The scene file (an orbit), or the keyframes' scene files.",
                                 "SCENE.json [B.json …]");
    parser.addOptions({
        {"orbit", "One turn around the view-up in N frames.", "N"},
        {"keyframes", "The scenes are keyframes: the camera slerped, TFs and lens blended."},
        {"frames", "With --keyframes: frames from the first key to the last (default: 2 s a "
                   "segment).",
         "N"},
        {"out",
         "FILE.mp4 (H.264, by ffmpeg), FILE.dcm (one Multi-frame Secondary Capture) or DIR (a "
         "series of single-frame captures); the last two need a DICOM series.",
         "FILE"},
        {"fps", "Frames a second.", "N", "25"},
        {"rays", "Rays per pixel: 1, 4 or 16.", "N", "1"},
        {"scale", "The viewport's pixels times this a side: 1, 2 or 4.", "N", "1"},
        {"json", "Print a JSON report on stdout."},
    });
    if (const int code = parseSubcommand(parser, "movie", args, 1, true); code >= 0)
        return code;
    const bool keyframes = parser.isSet("keyframes");
    if (keyframes == parser.isSet("orbit") || !parser.isSet("out")) {
        printError("movie", "one of --orbit N or --keyframes, and --out FILE.mp4|FILE.dcm|DIR, are "
                            "required");
        return ExitUsage;
    }
    if (keyframes ? parser.positionalArguments().size() < 2
                  : parser.positionalArguments().size() != 1) {
        printError("movie", keyframes ? "--keyframes needs two or more scene files"
                                      : "--orbit turns one scene");
        return ExitUsage;
    }
    const auto fps = wholeOption(parser, "fps", 1, 120);
    const auto rays = wholeOption(parser, "rays", 1, 16);
    const auto scale = wholeOption(parser, "scale", 1, 4);
    if (!fps || !rays || !scale)
        return ExitUsage;
    std::optional<int> frames;
    if (!keyframes)
        frames = wholeOption(parser, "orbit", 2, MaxFrames);
    else if (parser.isSet("frames"))
        frames = wholeOption(parser, "frames", 2, MaxFrames);
    else
        frames = std::min<int>(MaxFrames, *fps * 2 * int(parser.positionalArguments().size() - 1) + 1);
    if (!frames)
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
        if ((isDicomPath(out) || isFolderPath(out)) &&
            loaded.slicePaths.isEmpty()) { // said before the frames are rendered
            printError("movie",
                       writeMovie({QImage(1, 1, QImage::Format_RGB888)}, *fps, out, scene, loaded));
            return ExitBadInput;
        }
        const std::vector<Scene> scenes = movieScenes(parser, *frames, loaded);
        const std::vector<QImage> images = renderMovieFrames(
            scenes, loaded.volume, {*scale, *rays},
            [total = *frames, shown = -1](int frame, double) mutable {
                if (frame == std::exchange(shown, frame))
                    return;
                std::fprintf(stderr, "\rfovea movie: frame %d of %d", frame + 1, total);
                std::fflush(stderr);
            });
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
