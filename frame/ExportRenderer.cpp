#include "ExportRenderer.h"

#include "CpuSceneRenderer.h"
#include "TransferFunctionCache.h"

#include <algorithm>

namespace fovea {
namespace {

constexpr int StripRows = 32;

// Casts `rect` of the image in strips of rows, with `tf` and `settings`.
bool castInStrips(const CpuRayCaster& caster, const Camera& camera, QImage& image, PixelRect rect,
                  const PreparedTransferFunction& tf, const RayCastSettings& settings,
                  const std::function<void(int rows)>& rowsDone, const std::atomic<bool>* cancel) {
    for (int y = rect.y; y < rect.y + rect.height; y += StripRows) {
        if (cancel && cancel->load())
            return false;
        const PixelRect strip{rect.x, y, rect.width, std::min(StripRows, rect.y + rect.height - y)};
        caster.render(camera, image.width(), image.height(), strip, tf, settings, image.bits(),
                      image.bytesPerLine(), cancel);
        if (rowsDone)
            rowsDone(strip.height);
    }
    return !(cancel && cancel->load());
}

// One frame with `tables` (the volume's blocks, kept from frame to frame of a movie).
QImage renderWith(TransferFunctionCache& tables, const Scene& scene, ExportRender how,
                  const std::function<void(double)>& progress, const std::atomic<bool>* cancel) {
    const int scale = std::clamp(how.scale, 1, 8);
    Scene big = scene;
    big.viewportWidth = scene.viewportWidth * scale;
    big.viewportHeight = scene.viewportHeight * scale;
    big.raysPerPixel = how.raysPerPixel;
    big.camera = sceneCamera(scene, tables.volume()); // the view's camera: the same picture at any scale
    const Camera camera = *big.camera;
    QImage image(big.viewportWidth, big.viewportHeight, QImage::Format_RGBA8888);
    image.fill(Qt::black);
    const bool lens = scene.hasLens() && scene.roi && scene.mode == RenderMode::Hybrid;
    const PixelRect roi = lens ? PixelRect{scene.roi->x * scale, scene.roi->y * scale,
                                           scene.roi->width * scale, scene.roi->height * scale}
                               : PixelRect{};
    const double total = double(image.height()) + double(lens ? roi.height : 0);
    double done = 0;
    auto rowsDone = [&](int rows) {
        done += rows;
        if (progress)
            progress(std::min(done / total, 1.0));
    };
    RayCastSettings settings = sceneSettings(big, tables.volume());
    const CpuRayCaster caster(tables.volume(), tables.blocks());
    if (!castInStrips(caster, camera, image, {0, 0, image.width(), image.height()},
                      tables.prepare(big.tf), settings, rowsDone, cancel))
        return {};
    if (lens) {
        settings.shading = big.lensShadingOrPrimary();
        settings.blend = big.lensBlendOrPrimary();
        if (!castInStrips(caster, camera, image, roi, tables.prepare(big.lensTfOrPrimary()),
                          settings, rowsDone, cancel))
            return {};
    }
    return image;
}

} // namespace

QImage renderForExport(const Scene& scene, std::shared_ptr<const Volume> volume, ExportRender how,
                       const std::function<void(double)>& progress,
                       const std::atomic<bool>* cancel) {
    TransferFunctionCache tables(std::move(volume));
    return renderWith(tables, scene, how, progress, cancel);
}

std::vector<QImage> renderMovieFrames(const std::vector<Scene>& scenes,
                                      std::shared_ptr<const Volume> volume, ExportRender how,
                                      const std::function<void(int, double)>& progress,
                                      const std::atomic<bool>* cancel) {
    TransferFunctionCache tables(std::move(volume));
    std::vector<QImage> frames;
    for (size_t i = 0; i < scenes.size(); ++i) {
        const auto frameProgress = [&](double f) {
            if (progress)
                progress(int(i), (double(i) + f) / double(scenes.size()));
        };
        QImage frame = renderWith(tables, scenes[i], how, frameProgress, cancel);
        if (frame.isNull())
            return {};
        frames.push_back(std::move(frame));
    }
    return frames;
}

} // namespace fovea
