#include "FramePlanner.h"

#include "ContextBudget.h"
#include "CpuSceneRenderer.h"
#include "RayFootprint.h"
#include "TransferFunctionCache.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fovea {
namespace {

constexpr double InteractiveTargetMs = 80; // CPU-only drags aim for about 12 fps

QImage filled(int width, int height, Rgb background) {
    QImage image(width, height, QImage::Format_RGBA8888);
    image.fill(QColor::fromRgbF(float(background.r), float(background.g), float(background.b)));
    return image;
}

PixelRect wholeView(const Scene& scene) { return {0, 0, scene.viewportWidth, scene.viewportHeight}; }

} // namespace

FrameKeys FrameKeys::of(const Scene& scene) {
    // Every field of Scene, in order: a new field breaks this line until it
    // is given a key below.
    const auto& [volume, series, width, height, camera, tf, shading, lensTf, lensShading, classification, blend,
                 lensBlend, cuts, roi,
                 raysPerPixel, stepFactor, rayJitter, mode, sampleDistance, opacityUnitDistance, vramBudgetMiB, memoryBudgetMiB,
                 background] = scene;
    FrameKeys keys;
    // Where the voxels live changes no pixel: the memory budget is no key.
    (void)memoryBudgetMiB;
    keys.context = {volume, series, width, height, camera, tf, shading, classification, blend, cuts, rayJitter, mode,
                    sampleDistance, opacityUnitDistance, vramBudgetMiB, background};
    keys.sampling = {raysPerPixel, stepFactor};
    keys.lens = {lensTf, lensShading, lensBlend};
    keys.roi = roi;
    return keys;
}

Staleness Staleness::between(const std::optional<FrameKeys>& shown, const FrameKeys& next) {
    if (!shown)
        return {true, true, true, true};
    Staleness s;
    s.context = shown->context != next.context;
    s.cache = s.context || shown->sampling != next.sampling;
    s.lens = s.cache || shown->lens != next.lens;
    s.roi = shown->roi != next.roi;
    return s;
}

int64_t CpuWork::pixels() const {
    int64_t n = 0;
    for (const PixelRect& r : rects)
        n += r.area();
    return n;
}

RayCastStats castCpuWork(TransferFunctionCache& tables, const Scene& scene, const CpuWork& work, uint8_t* rgba,
                         const std::atomic<bool>* cancel) {
    const PreparedTransferFunction& tf = tables.prepare(work.lens ? scene.lensTfOrPrimary() : scene.tf);
    RayCastSettings settings = work.settings;
    settings.shading = work.lens ? scene.lensShadingOrPrimary() : scene.shading;
    settings.blend = work.lens ? scene.lensBlendOrPrimary() : scene.blend;
    const CpuRayCaster caster(tables.volume(), tables.blocks());
    const Camera camera = sceneCamera(scene, tables.volume());
    const int w = scene.viewportWidth, h = scene.viewportHeight;
    // A volume on disk: what the rays will read is asked for ahead, and held
    // to the memory budget afterwards.
    VoxelResidency& residency = tables.residency();
    IndexBox footprint;
    if (tables.volume().onDisk())
        for (const PixelRect& r : work.rects)
            footprint = enclosing(footprint, rayFootprint(camera, w, h, r, tables.volume().geometry()));
    residency.willRead(footprint);
    RayCastStats total;
    for (const PixelRect& r : work.rects) {
        const RayCastStats s = caster.render(camera, w, h, r, tf, settings, rgba, int64_t(w) * 4, cancel);
        total.samples += s.samples;
        total.skips += s.skips;
        total.rays += s.rays;
        total.kernel = s.kernel;
        if (s.cancelled || (cancel && cancel->load())) {
            total.cancelled = true;
            break;
        }
    }
    residency.didRead(footprint);
    return total;
}

RayCastSettings contextSettings(const Scene& scene, const Volume& volume) {
    RayCastSettings s = sceneSettings(scene, volume);
    s.raysPerPixel = 1;
    s.stepFactor = 1;
    return s;
}

FramePlanner::FramePlanner(std::shared_ptr<const Volume> volume, GlLimits limits)
    : m_volume(std::move(volume)), m_limits(std::move(limits)) {}

bool FramePlanner::lensActive(const Scene& scene) const {
    return scene.mode == RenderMode::Hybrid && scene.hasLens() && scene.roi;
}

RayCastSettings FramePlanner::cpuSettings(const Scene& scene, const PlanOptions& options) const {
    RayCastSettings s = sceneSettings(scene, *m_volume);
    if (scene.mode == RenderMode::Cpu && options.interacting) {
        // Coarser while dragging, by as much as the last full frame needs to
        // hold about InteractiveTargetMs.
        const double factor = std::clamp(std::ceil(options.lastFullCpuMs / InteractiveTargetMs), 1.0, 4.0);
        s.sampleDistance *= factor;
        s.raysPerPixel = 1;
        s.stepFactor = 1;
    }
    return s;
}

FramePlan FramePlanner::plan(const Scene& scene, const PlanOptions& options) {
    const FrameKeys keys = FrameKeys::of(scene);
    FramePlan plan;
    plan.stale = Staleness::between(m_shownKeys, keys);
    const int w = scene.viewportWidth, h = scene.viewportHeight;
    if (plan.stale.cache) {
        m_cache.reset(w, h);
        m_lensCache.reset(w, h);
    } else if (plan.stale.lens) {
        m_lensCache.reset(w, h);
    }
    if (!options.keepFullResolution && plan.stale.roi)
        m_cache.reset(w, h);
    if (plan.stale.context)
        m_context = QImage(); // the background until the GPU's picture is there
    m_shown = scene;
    m_shownKeys = keys;

    plan.contextPass = plan.stale.context && scene.mode != RenderMode::Cpu;
    if (scene.mode != RenderMode::Cpu) {
        plan.contextSettings = contextSettings(scene, *m_volume);
        plan.contextBudgetBytes = sceneBudgetBytes(scene, m_limits, options.vramBudgetOverrideMiB);
    }
    CpuWork& cpu = plan.cpu;
    cpu.settings = cpuSettings(scene, options);
    cpu.lens = lensActive(scene);
    switch (scene.mode) {
    case RenderMode::Gpu:
        break;
    case RenderMode::Cpu:
        cpu.kind = options.interacting ? CpuWork::Kind::Coarse : CpuWork::Kind::Roi;
        cpu.rects = options.interacting ? std::vector<PixelRect>{wholeView(scene)} : m_cache.missing(wholeView(scene));
        break;
    case RenderMode::Hybrid:
        if (scene.roi)
            cpu.rects = cpu.lens ? m_lensCache.missing(*scene.roi) : m_cache.missing(*scene.roi);
        break;
    }
    const double viewPixels = double(w) * double(h);
    plan.roiFraction = scene.mode == RenderMode::Cpu ? 1.0
                       : scene.roi && scene.mode == RenderMode::Hybrid
                           ? double(clipToView(*scene.roi, w, h).area()) / viewPixels
                           : 0.0;
    plan.waitForCpu = scene.mode == RenderMode::Cpu && !cpu.rects.empty();
    return plan;
}

void FramePlanner::forgetShown() {
    m_shown.reset();
    m_shownKeys.reset();
}

bool FramePlanner::isCurrent(const Scene& scene) const {
    return m_shownKeys && !Staleness::between(m_shownKeys, FrameKeys::of(scene)).pixels();
}

std::optional<CpuWork> FramePlanner::nextRefinement() const {
    if (!m_shown || m_shown->mode != RenderMode::Hybrid || complete())
        return std::nullopt;
    const Scene& scene = *m_shown;
    const int w = scene.viewportWidth, h = scene.viewportHeight;
    const std::optional<PixelRect> roi = scene.roi ? std::optional(clipToView(*scene.roi, w, h)) : std::nullopt;
    const double cx = roi ? roi->x + roi->width / 2.0 : w / 2.0;
    const double cy = roi ? roi->y + roi->height / 2.0 : h / 2.0;
    // Under an active lens the primary TF's pixels are hidden: those come last.
    const bool lens = lensActive(scene);
    const PixelRect under = roi.value_or(PixelRect{}); // an active lens has a ROI
    auto hidden = [&](PixelRect t) {
        return lens && t.x >= under.x && t.y >= under.y && t.x + t.width <= under.x + under.width &&
               t.y + t.height <= under.y + under.height;
    };
    double best = std::numeric_limits<double>::infinity();
    std::vector<PixelRect> bestRects;
    for (int y = 0; y < h; y += TileSize)
        for (int x = 0; x < w; x += TileSize) {
            const PixelRect tile = clipToView({x, y, TileSize, TileSize}, w, h);
            const double dx = tile.x + tile.width / 2.0 - cx, dy = tile.y + tile.height / 2.0 - cy;
            const double distance = dx * dx + dy * dy + (hidden(tile) ? 1e18 : 0.0);
            if (distance >= best)
                continue;
            std::vector<PixelRect> rects = m_cache.missing(tile);
            if (rects.empty())
                continue;
            best = distance;
            bestRects = std::move(rects);
        }
    if (bestRects.empty())
        return std::nullopt;
    CpuWork work;
    work.rects = std::move(bestRects);
    work.settings = sceneSettings(scene, *m_volume);
    work.kind = CpuWork::Kind::Refinement;
    return work;
}

void FramePlanner::setContextImage(const QImage& image) { m_context = image; }

void FramePlanner::store(const CpuWork& work, const uint8_t* rgba, int64_t strideBytes) {
    if (!m_shown)
        return;
    if (work.kind == CpuWork::Kind::Coarse) {
        m_coarse = QImage(rgba, m_shown->viewportWidth, m_shown->viewportHeight, int(strideBytes),
                          QImage::Format_RGBA8888)
                       .copy();
        return;
    }
    m_coarse = QImage();
    for (const PixelRect& r : work.rects)
        (work.lens ? m_lensCache : m_cache).store(rgba, strideBytes, r);
}

QImage FramePlanner::compose() const {
    if (!m_shown)
        return {};
    const Scene& scene = *m_shown;
    const QSize size(scene.viewportWidth, scene.viewportHeight);
    QImage frame = m_context.size() == size ? m_context.copy()
                                            : filled(scene.viewportWidth, scene.viewportHeight, scene.background);
    if (!m_coarse.isNull() && m_coarse.size() == size && scene.mode == RenderMode::Cpu && m_cache.heldPixels() == 0)
        frame = m_coarse.copy();
    m_cache.drawOver(frame);
    if (lensActive(scene))
        m_lensCache.drawOver(frame, &*scene.roi);
    return frame;
}

bool FramePlanner::complete() const {
    return m_cache.width() > 0 && m_cache.heldPixels() == int64_t(m_cache.width()) * m_cache.height();
}

} // namespace fovea
