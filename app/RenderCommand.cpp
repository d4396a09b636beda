#include "CommandLine.h"
#include "Commands.h"
#include "ContextBudget.h"
#include "ContextPass.h"
#include "CpuSceneRenderer.h"
#include "FullResolutionCache.h"
#include "Median.h"
#include "Scene.h"
#include "VolumeLoader.h"

#include <QElapsedTimer>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QPainter>

#include <algorithm>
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

// The ROI outline and a green tint on the full-resolution pixels, as the
// workstation's overlay draws them.
void drawOverlay(QImage& image, PixelRect roi) {
    QPainter painter(&image);
    painter.fillRect(QRect(roi.x, roi.y, roi.width, roi.height), QColor(0, 255, 80, 70));
    painter.setPen(QPen(QColor(255, 200, 0), 1.5, Qt::DashLine));
    painter.drawRect(QRectF(roi.x + 0.5, roi.y + 0.5, roi.width - 1, roi.height - 1));
}

// Both passes, one after the other (on llvmpipe the "GPU" is these same
// cores, so running them side by side would only blur the split): the
// context over the whole view, then the ROI at full resolution with the
// lens TF when there is one, composed over it.
FrameReport renderHybrid(const Scene& scene, const LoadedVolume& loaded, const RenderOptions& options,
                         QElapsedTimer& prepareTimer) {
    OffscreenGl gl;
    const GlLimits limits = queryGlLimits();
    const Volume& volume = *loaded.volume;
    ContextPass pass(loaded.volume);
    pass.build(sceneBudgetBytes(scene, limits, options.vramBudgetMiB), limits.maxTexture3D);
    pass.setTransferFunction(scene.tf);
    const Camera camera = sceneCamera(scene, volume);
    const RayCastSettings gpuSettings = contextSettings(scene, volume);
    const int w = scene.viewportWidth, h = scene.viewportHeight;
    pass.render(camera, w, h, gpuSettings); // upload and shader compile: preparation
    const MinMaxBlocks blocks(volume);
    const PreparedTransferFunction roiTf(scene.lensTf.value_or(scene.tf), volume, blocks);
    const PixelRect roi = scene.roi ? clipToView(*scene.roi, w, h) : PixelRect{};
    FrameReport report;
    report.msPrepare = elapsedMs(prepareTimer);

    std::vector<double> totals, contexts, rois;
    std::vector<uint8_t> full(size_t(w) * size_t(h) * 4);
    for (int i = 0; i < options.frames; ++i) {
        QElapsedTimer frameTimer;
        frameTimer.start();
        contexts.push_back(pass.render(camera, w, h, gpuSettings));
        report.image = pass.readFrame();
        QElapsedTimer roiTimer;
        roiTimer.start();
        CpuRayCaster(volume, blocks).render(camera, w, h, roi, roiTf, sceneSettings(scene, volume), full.data(),
                                            int64_t(w) * 4);
        for (int y = roi.y; y < roi.y + roi.height; ++y)
            std::memcpy(report.image.scanLine(y) + size_t(roi.x) * 4, &full[(size_t(y) * size_t(w) + size_t(roi.x)) * 4],
                        size_t(roi.width) * 4);
        rois.push_back(elapsedMs(roiTimer));
        totals.push_back(elapsedMs(frameTimer));
    }
    for (const QString& warning : pass.warnings())
        printError("render", warning);
    if (options.overlay && roi.area() > 0)
        drawOverlay(report.image, roi);
    report.msTotal = median(totals);
    report.msContext = median(contexts);
    report.msRoi = median(rois);
    report.roiPixels = roi.area();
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
    options.overlay = parser.isSet("overlay");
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
        const LoadedVolume loaded = loadVolume(scene.volume);
        for (const QString& w : loaded.warnings)
            printError("render", w);
        checkSceneForVolume(scene, *loaded.volume);
        const FrameReport report = scene.mode == RenderMode::Cpu   ? renderCpu(scene, loaded, options, prepareTimer)
                                   : scene.mode == RenderMode::Gpu ? renderGpu(scene, loaded, options, prepareTimer)
                                                                   : renderHybrid(scene, loaded, options, prepareTimer);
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
    } catch (const std::exception& e) {
        printError("render", QString::fromUtf8(e.what()).simplified());
    } catch (...) {
        printError("render", "an unknown error stopped the render");
    }
    return ExitBadInput;
}

} // namespace fovea
