#include "CommandLine.h"
#include "Commands.h"
#include "CpuSceneRenderer.h"
#include "Scene.h"
#include "VolumeLoader.h"

#include <QElapsedTimer>
#include <QFileInfo>
#include <QJsonDocument>
#include <QJsonObject>

#include <algorithm>
#include <cstdio>
#include <vector>

namespace fovea {
namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double elapsedMs(const QElapsedTimer& t) { return double(t.nsecsElapsed()) / 1e6; }

} // namespace

int runRenderCommand(const QStringList& args) {
    QCommandLineParser parser;
    parser.setApplicationDescription("Render one frame of a scene file headless.");
    parser.addPositionalArgument("scene", "Scene file (JSON).");
    const QCommandLineOption out("out", "PNG file to write.", "FRAME.png");
    const QCommandLineOption json("json", "Print timings and frame facts as one JSON object.");
    const QCommandLineOption frames("frames", "Render the frame N times and report medians.", "N", "1");
    const QCommandLineOption overlay("overlay", "Draw the ROI outline and full-resolution overlay.");
    parser.addOptions({out, json, frames, overlay});
    if (const int code = parseSubcommand(parser, "render", args, 1); code >= 0)
        return code;
    if (!parser.isSet(out)) {
        printError("render", "--out FRAME.png is required");
        return ExitUsage;
    }
    bool framesOk = false;
    const int frameCount = parser.value(frames).toInt(&framesOk);
    if (!framesOk || frameCount < 1 || frameCount > 10000) {
        printError("render", "--frames must be a whole number from 1 to 10000");
        return ExitUsage;
    }

    try {
        QElapsedTimer prepareTimer;
        prepareTimer.start();
        QStringList unknown;
        Scene scene = Scene::load(parser.positionalArguments().first(), &unknown);
        for (const QString& key : unknown)
            printError("render", QStringLiteral("ignoring unknown scene key \"%1\"").arg(key));
        if (scene.mode != RenderMode::Cpu) {
            printError("render", QStringLiteral("mode \"%1\" is not yet available; this build renders "
                                                "\"mode\": \"cpu\"")
                                     .arg(renderModeName(scene.mode)));
            return ExitNotAvailable;
        }
        const LoadedVolume loaded = loadVolume(scene.volume);
        for (const QString& w : loaded.warnings)
            printError("render", w);
        CpuSceneRenderer renderer(loaded.volume);
        renderer.prepare(scene.tf);
        const double msPrepare = elapsedMs(prepareTimer);

        std::vector<double> totals;
        CpuSceneRenderer::Frame frame;
        for (int i = 0; i < frameCount; ++i) {
            QElapsedTimer frameTimer;
            frameTimer.start();
            frame = renderer.render(scene);
            totals.push_back(elapsedMs(frameTimer));
        }
        const QImage rgb = frame.image.convertToFormat(QImage::Format_RGB888);
        const QString outPath = parser.value(out);
        if (!rgb.save(outPath, "PNG")) {
            printError("render", QStringLiteral("cannot write %1").arg(outPath));
            return ExitBadInput;
        }
        if (parser.isSet(json)) {
            const double ms = median(totals);
            const QJsonObject o{{"ms_prepare", msPrepare},
                                {"ms_total", ms},
                                {"ms_context", QJsonValue::Null},
                                {"ms_roi", ms},
                                {"scale_factor", QJsonValue::Null},
                                {"context_dims", QJsonValue::Null},
                                {"roi_pixels", qint64(scene.viewportWidth) * scene.viewportHeight},
                                {"samples", qint64(frame.stats.samples)},
                                {"skips", qint64(frame.stats.skips)},
                                {"frames", frameCount},
                                {"mode", renderModeName(scene.mode)},
                                {"out", QFileInfo(outPath).absoluteFilePath()}};
            std::fputs(QJsonDocument(o).toJson(QJsonDocument::Compact).constData(), stdout);
            std::fputs("\n", stdout);
        }
        return ExitOk;
    } catch (const SceneError& e) {
        printError("render", e.what());
    } catch (const InputError& e) {
        printError("render", e.what());
    } catch (const std::bad_alloc&) {
        printError("render", "out of memory");
    }
    return ExitBadInput;
}

} // namespace fovea
