#include "CommandLine.h"
#include "Commands.h"
#include "ContextBudget.h"
#include "ContextPass.h"
#include "CpuSceneRenderer.h"
#include "Scene.h"
#include "VolumeLoader.h"

#include <QElapsedTimer>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <vector>

namespace fovea {
namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double elapsedMs(const QElapsedTimer& t) { return double(t.nsecsElapsed()) / 1e6; }

struct RenderOptions {
    int frames = 1;
    std::optional<double> vramBudgetMiB;
};

// What `--json` reports; a part the mode does not have stays null.
struct FrameReport {
    QImage image;
    double msPrepare = 0, msTotal = 0;
    std::optional<double> msContext, msRoi;
    std::optional<ContextScale> context;
    std::optional<int64_t> roiPixels, samples, skips;

    QJsonObject toJson(const Scene& scene, int frames, const QString& out) const {
        auto orNull = [](const auto& v) { return v ? QJsonValue(double(*v)) : QJsonValue(QJsonValue::Null); };
        QJsonValue dims = QJsonValue::Null;
        if (context)
            dims = QJsonArray{qint64(context->dims.x), qint64(context->dims.y), qint64(context->dims.z)};
        return {{"ms_prepare", msPrepare},
                {"ms_total", msTotal},
                {"ms_context", orNull(msContext)},
                {"ms_roi", orNull(msRoi)},
                {"scale_factor", context ? QJsonValue(context->factor) : QJsonValue(QJsonValue::Null)},
                {"context_dims", dims},
                {"roi_pixels", orNull(roiPixels)},
                {"samples", orNull(samples)},
                {"skips", orNull(skips)},
                {"frames", frames},
                {"mode", renderModeName(scene.mode)},
                {"out", QFileInfo(out).absoluteFilePath()}};
    }
};

FrameReport renderCpu(const Scene& scene, const LoadedVolume& loaded, const RenderOptions& options,
                      QElapsedTimer& prepareTimer) {
    CpuSceneRenderer renderer(loaded.volume);
    renderer.prepare(scene.tf);
    FrameReport report;
    report.msPrepare = elapsedMs(prepareTimer);
    std::vector<double> totals;
    CpuSceneRenderer::Frame frame;
    for (int i = 0; i < options.frames; ++i) {
        QElapsedTimer frameTimer;
        frameTimer.start();
        frame = renderer.render(scene);
        totals.push_back(elapsedMs(frameTimer));
    }
    report.image = frame.image;
    report.msTotal = median(totals);
    report.msRoi = report.msTotal;
    report.roiPixels = int64_t(scene.viewportWidth) * scene.viewportHeight;
    report.samples = frame.stats.samples;
    report.skips = frame.stats.skips;
    return report;
}

// The context pass over the whole view: one ray per pixel and the scene's
// sample distance (oversampling is the CPU pass's, inside the ROI).
RayCastSettings contextSettings(const Scene& scene, const Volume& volume) {
    RayCastSettings s = sceneSettings(scene, volume);
    s.raysPerPixel = 1;
    s.stepFactor = 1;
    return s;
}

FrameReport renderGpu(const Scene& scene, const LoadedVolume& loaded, const RenderOptions& options,
                      QElapsedTimer& prepareTimer) {
    OffscreenGl gl;
    const GlLimits limits = queryGlLimits();
    ContextPass pass(loaded.volume);
    pass.build(sceneBudgetBytes(scene, limits, options.vramBudgetMiB), limits.maxTexture3D);
    pass.setTransferFunction(scene.tf);
    const Camera camera = sceneCamera(scene, *loaded.volume);
    const RayCastSettings settings = contextSettings(scene, *loaded.volume);
    pass.upload(settings);
    // The driver compiles the shader for the GPU at its first draw: that is
    // preparation, not frame time.
    pass.render(camera, scene.viewportWidth, scene.viewportHeight, settings);
    FrameReport report;
    report.msPrepare = elapsedMs(prepareTimer);
    std::vector<double> totals;
    for (int i = 0; i < options.frames; ++i)
        totals.push_back(pass.render(camera, scene.viewportWidth, scene.viewportHeight, settings));
    for (const QString& w : pass.warnings())
        printError("render", w);
    report.image = pass.readFrame();
    report.msTotal = median(totals);
    report.msContext = report.msTotal;
    report.context = pass.scale();
    return report;
}

int parseOptions(QCommandLineParser& parser, const QStringList& args, RenderOptions& options) {
    parser.setApplicationDescription("Render one frame of a scene file headless.");
    parser.addPositionalArgument("scene", "Scene file (JSON).");
    parser.addOptions({{"out", "PNG file to write.", "FRAME.png"},
                       {"json", "Print timings and frame facts as one JSON object."},
                       {"frames", "Render the frame N times and report medians.", "N", "1"},
                       {"overlay", "Draw the ROI outline and full-resolution overlay."},
                       {"vram-budget", "GPU memory for the context volume, overriding the scene.", "MiB"}});
    if (const int code = parseSubcommand(parser, "render", args, 1); code >= 0)
        return code;
    if (!parser.isSet("out")) {
        printError("render", "--out FRAME.png is required");
        return ExitUsage;
    }
    bool ok = false;
    options.frames = parser.value("frames").toInt(&ok);
    if (!ok || options.frames < 1 || options.frames > 10000) {
        printError("render", "--frames must be a whole number from 1 to 10000");
        return ExitUsage;
    }
    if (parser.isSet("vram-budget")) {
        const double mib = parser.value("vram-budget").toDouble(&ok);
        if (!ok || !(mib > 0)) {
            printError("render", "--vram-budget must be a positive number of MiB");
            return ExitUsage;
        }
        options.vramBudgetMiB = mib;
    }
    return -1;
}

} // namespace

int runRenderCommand(const QStringList& args) {
    QCommandLineParser parser;
    RenderOptions options;
    if (const int code = parseOptions(parser, args, options); code >= 0)
        return code;
    try {
        QElapsedTimer prepareTimer;
        prepareTimer.start();
        QStringList unknown;
        const Scene scene = Scene::load(parser.positionalArguments().first(), &unknown);
        for (const QString& key : unknown)
            printError("render", QStringLiteral("ignoring unknown scene key \"%1\"").arg(key));
        if (scene.mode == RenderMode::Hybrid) {
            printError("render", "mode \"hybrid\" is not yet available; this build renders \"cpu\" and \"gpu\"");
            return ExitNotAvailable;
        }
        const LoadedVolume loaded = loadVolume(scene.volume);
        for (const QString& w : loaded.warnings)
            printError("render", w);
        const FrameReport report = scene.mode == RenderMode::Cpu ? renderCpu(scene, loaded, options, prepareTimer)
                                                                 : renderGpu(scene, loaded, options, prepareTimer);
        const QString outPath = parser.value("out");
        if (!report.image.convertToFormat(QImage::Format_RGB888).save(outPath, "PNG")) {
            printError("render", QStringLiteral("cannot write %1").arg(outPath));
            return ExitBadInput;
        }
        if (parser.isSet("json")) {
            const QJsonObject o = report.toJson(scene, options.frames, outPath);
            std::fputs(QJsonDocument(o).toJson(QJsonDocument::Compact).constData(), stdout);
            std::fputs("\n", stdout);
        }
        return ExitOk;
    } catch (const SceneError& e) {
        printError("render", e.what());
    } catch (const InputError& e) {
        printError("render", e.what());
    } catch (const GlError& e) {
        printError("render", e.what());
    } catch (const std::bad_alloc&) {
        printError("render", "out of memory");
    }
    return ExitBadInput;
}

} // namespace fovea
