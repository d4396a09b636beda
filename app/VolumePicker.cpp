#include "VolumePicker.h"

#include "CpuSceneRenderer.h"

#include <QtConcurrent/QtConcurrentRun>

namespace fovea {
namespace {

constexpr double PickOpacity = 0.5;

bool insideRoi(const Scene& scene, QPointF pixel) {
    if (!scene.roi)
        return false;
    const PixelRect& r = *scene.roi;
    return pixel.x() >= r.x && pixel.x() < r.x + r.width && pixel.y() >= r.y &&
           pixel.y() < r.y + r.height;
}

} // namespace

std::optional<Vec3> pickInScene(TransferFunctionCache& tables, const Scene& scene, QPointF pixel) {
    const Volume& volume = tables.volume();
    if (volume.isEmpty() || scene.viewportWidth < 1 || scene.viewportHeight < 1)
        return std::nullopt;
    const bool lens = scene.mode == RenderMode::Hybrid && scene.hasLens() && insideRoi(scene, pixel);
    RayCastSettings settings = sceneSettings(scene, volume);
    settings.shading = lens ? scene.lensShadingOrPrimary() : scene.shading;
    settings.blend = lens ? scene.lensBlendOrPrimary() : scene.blend; // a MIP pick lands on the maximum
    const PreparedTransferFunction& tf = tables.prepare(lens ? scene.lensTfOrPrimary() : scene.tf);
    const CpuRayCaster caster(volume, tables.blocks());
    const auto hit =
        caster.pick(sceneCamera(scene, volume), scene.viewportWidth, scene.viewportHeight,
                    pixel.x(), pixel.y(), tf, settings, PickOpacity);
    if (!hit)
        return std::nullopt;
    return hit->point;
}

VolumePicker::VolumePicker(QObject* parent)
    : QObject(parent), m_watcher(new QFutureWatcher<std::optional<Vec3>>(this)) {
    connect(m_watcher, &QFutureWatcher<std::optional<Vec3>>::finished, this, [this] {
        const std::optional<Vec3> point =
            m_watcher->future().resultCount() > 0 ? m_watcher->result() : std::optional<Vec3>{};
        if (m_runningGeneration != m_generation)
            return; // a pick in the volume before this one
        if (m_pending) {
            auto [scene, pixel] = *m_pending;
            m_pending.reset();
            start(scene, pixel);
            return; // the newer pick answers instead
        }
        emit picked(point);
    });
}

VolumePicker::~VolumePicker() {
    m_watcher->waitForFinished();
}

void VolumePicker::setVolume(std::shared_ptr<const Volume> volume) {
    m_watcher->waitForFinished();
    m_pending.reset();
    ++m_generation;
    m_tables = volume ? std::make_shared<TransferFunctionCache>(std::move(volume)) : nullptr;
}

void VolumePicker::pick(const Scene& scene, QPointF pixel) {
    if (!m_tables)
        return;
    if (m_watcher->isRunning()) {
        m_pending = {scene, pixel};
        return;
    }
    start(scene, pixel);
}

void VolumePicker::start(const Scene& scene, QPointF pixel) {
    m_runningGeneration = m_generation;
    m_watcher->setFuture(
        QtConcurrent::run([tables = m_tables, scene, pixel]() -> std::optional<Vec3> {
            try {
                return pickInScene(*tables, scene, pixel);
            } catch (const std::exception&) { // a scene the caster refuses picks nothing
                return std::nullopt;
            }
        }));
}

} // namespace fovea
