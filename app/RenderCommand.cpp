#include "CommandLine.h"
#include "Commands.h"
#include "ContextBudget.h"
#include "ContextPass.h"
#include "CpuSceneRenderer.h"
#include "FullResolutionCache.h"
#include "HeadlessRenderer.h"
#include "ExportFile.h"
#include "Median.h"
#include "Scene.h"
#include "MemoryBudget.h"
#include "VolumeLoader.h"

#include <QElapsedTimer>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QPainter>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <vector>

namespace fovea {
namespace {

double elapsedMs(const QElapsedTimer& t) { return double(t.nsecsElapsed()) / 1e6; }

struct RenderOptions {
    int frames = 1;
    bool overlay = false;
    bool serial = false;
    std::optional<double> vramBudgetMiB;
};

// What `--json` reports; a part the mode does not have stays null.
struct FrameReport {
    QImage image;
    double msPrepare = 0;
    std::vector<HeadlessTimes> frames;
    std::optional<ContextScale> context;
    std::optional<int64_t> roiPixels;
    bool voxelsOnDisk = false;
    CacheUse cache = CacheUse::None;

    // The median of one figure over the frames; null when the mode lacks it.
    QJsonValue median(double HeadlessTimes::*part) const {
        std::vector<double> values;
        for (const HeadlessTimes& t : frames)
            if (std::isfinite(t.*part))
                values.push_back(t.*part);
        return values.empty() ? QJsonValue(QJsonValue::Null) : QJsonValue(fovea::median(values));
    }

    QJsonObject toJson(const Scene& scene, int frameCount, const QString& out) const {
        auto orNull = [](const auto& v) { return v ? QJsonValue(double(*v)) : QJsonValue(QJsonValue::Null); };
        QJsonValue dims = QJsonValue::Null;
        if (context)
            dims = QJsonArray{qint64(context->dims.x), qint64(context->dims.y), qint64(context->dims.z)};
        const bool cpuOnly = scene.mode == RenderMode::Cpu;
        const RayCastStats& stats = frames.back().cpuStats;
        return {{"ms_prepare", msPrepare},
                {"ms_total", median(&HeadlessTimes::total)},
                {"ms_context", median(&HeadlessTimes::context)},
                {"ms_roi", median(&HeadlessTimes::roi)},
                {"ms_compose", median(&HeadlessTimes::compose)},
                {"overlap", median(&HeadlessTimes::overlap)},
                {"scale_factor", context ? QJsonValue(context->factor) : QJsonValue(QJsonValue::Null)},
                {"context_dims", dims},
                {"roi_pixels", orNull(roiPixels)},
                {"samples", cpuOnly ? QJsonValue(double(stats.samples)) : QJsonValue(QJsonValue::Null)},
                {"skips", cpuOnly ? QJsonValue(double(stats.skips)) : QJsonValue(QJsonValue::Null)},
                // The CPU pass's kernel, where it cast any ray (RayCastStats::kernel).
                {"kernel", stats.rays > 0 ? QJsonValue(kernelName(stats.kernel)) : QJsonValue(QJsonValue::Null)},
                {"frames", frameCount},
                {"mode", renderModeName(scene.mode)},
                {"shading", scene.shading.enabled || (scene.lensTf && scene.lensShadingOrPrimary().enabled)},
                {"voxels_on_disk", voxelsOnDisk},
                {"volume_cache", cacheUseName(cache)},
                {"classification", classificationName(scene.classification)},
                {"blend", blendName(scene.blend)},
                {"lens_blend", scene.hasLens() ? QJsonValue(blendName(scene.lensBlendOrPrimary())) : QJsonValue(QJsonValue::Null)},
                {"crop", scene.cuts.crop.has_value()},
                {"clip_planes", int(scene.cuts.clipPlanes.size())},
                {"out", QFileInfo(out).absoluteFilePath()}};
    }
};

// The ROI outline and a green tint on the full-resolution pixels, as the
// workstation's overlay draws them.
void drawOverlay(QImage& image, PixelRect roi) {
    QPainter painter(&image);
    painter.fillRect(QRect(roi.x, roi.y, roi.width, roi.height), QColor(0, 255, 80, 70));
    painter.setPen(QPen(QColor(255, 200, 0), 1.5, Qt::DashLine));
    painter.drawRect(QRectF(roi.x + 0.5, roi.y + 0.5, roi.width - 1, roi.height - 1));
}

// Every mode goes through the workstation's frame: the planner, the CPU
// job first and the GL pass beside it (--serial: after it), one compose.
FrameReport renderFrames(const Scene& scene, const LoadedVolume& loaded, const RenderOptions& options,
                         QElapsedTimer& prepareTimer) {
    std::optional<OffscreenGl> gl;
    GlLimits limits;
    if (scene.mode != RenderMode::Cpu) {
        gl.emplace();
        limits = queryGlLimits();
    }
    HeadlessRenderer renderer(loaded.volume, limits, options.vramBudgetMiB);
    renderer.prepare(scene);
    FrameReport report;
    report.msPrepare = elapsedMs(prepareTimer);
    report.voxelsOnDisk = loaded.volume->onDisk();
    report.cache = loaded.cache;
    for (int i = 0; i < options.frames; ++i) {
        HeadlessTimes times;
        report.image = renderer.render(scene, !options.serial, &times);
        report.frames.push_back(times);
    }
    const int w = scene.viewportWidth, h = scene.viewportHeight;
    if (const ContextPass* pass = renderer.contextPass()) {
        for (const QString& warning : pass->warnings())
            printError("render", warning);
        report.context = pass->scale();
    }
    if (scene.mode == RenderMode::Cpu)
        report.roiPixels = int64_t(w) * h;
    else if (scene.mode == RenderMode::Hybrid)
        report.roiPixels = scene.roi ? clipToView(*scene.roi, w, h).area() : 0;
    const PixelRect roi = scene.roi ? clipToView(*scene.roi, w, h) : PixelRect{};
    if (options.overlay && scene.mode == RenderMode::Hybrid && roi.area() > 0)
        drawOverlay(report.image, roi);
    return report;
}

int parseOptions(QCommandLineParser& parser, const QStringList& args, RenderOptions& options) {
    parser.setApplicationDescription("Render one frame of a scene file headless.");
    parser.addPositionalArgument("scene", "Scene file (JSON).");
    parser.addOptions({{"out", "File to write: PNG, TIFF (.tif) or DICOM Secondary Capture (.dcm, for a DICOM series).", "FRAME.png"},
                       {"json", "Print timings and frame facts as one JSON object."},
                       {"frames", "Render the frame N times and report medians.", "N", "1"},
                       {"overlay", "Draw the ROI outline and full-resolution overlay."},
                       {"serial", "Run the GPU pass before the CPU pass instead of beside it (the baseline)."},
                       {"vram-budget", "GPU memory for the context volume, overriding the scene.", "MiB"}});
    if (const int code = parseSubcommand(parser, "render", args, 1); code >= 0)
        return code;
    if (!parser.isSet("out")) {
        printError("render", "--out FRAME.png is required");
        return ExitUsage;
    }
    options.overlay = parser.isSet("overlay");
    options.serial = parser.isSet("serial");
    bool ok = false;
    options.frames = parser.value("frames").toInt(&ok);
    if (!ok || options.frames < 1 || options.frames > 10000) {
        printError("render", "--frames must be a whole number from 1 to 10000");
        return ExitUsage;
    }
    if (parser.isSet("vram-budget")) {
        const double mib = parser.value("vram-budget").toDouble(&ok);
        if (!ok || !(mib >= SceneLimits::MinVramBudgetMiB && mib <= SceneLimits::MaxVramBudgetMiB)) {
            printError("render", QStringLiteral("--vram-budget must be from %1 to %2 MiB")
                                     .arg(SceneLimits::MinVramBudgetMiB)
                                     .arg(SceneLimits::MaxVramBudgetMiB, 0, 'f', 0));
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
        LoadOptions load;
        load.seriesUid = scene.series;
        applyMemoryBudget(scene.memoryBudgetMiB);
        const LoadedVolume loaded = loadVolume(scene.volume, load);
        for (const QString& w : loaded.warnings)
            printError("render", w);
        checkSceneForVolume(scene, *loaded.volume);
        const QString outPath = parser.value("out");
        if (isDicomPath(outPath) && loaded.slicePaths.isEmpty()) { // said before the frames are rendered
            printError("render", writeExport({}, outPath, scene, loaded));
            return ExitBadInput;
        }
        const FrameReport report = renderFrames(scene, loaded, options, prepareTimer);
        if (const QString error = writeExport(report.image, outPath, scene, loaded); !error.isEmpty()) {
            printError("render", error);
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
    } catch (const std::exception& e) {
        printError("render", QString::fromUtf8(e.what()).simplified());
    } catch (...) {
        printError("render", "an unknown error stopped the render");
    }
    return ExitBadInput;
}

} // namespace fovea
