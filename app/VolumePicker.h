#pragma once

#include "Scene.h"
#include "TransferFunctionCache.h"

#include <QFutureWatcher>
#include <QObject>
#include <QPointF>
#include <memory>
#include <optional>

namespace fovea {

// The patient-space point the user sees at view pixel `pixel` of a scene:
// CpuRayCaster::pick through that pixel's centre with the TF the pixel is
// shown with (the lens TF inside the ROI while the lens is on), the ray's
// accumulated opacity reaching one half. None where the ray stays clearer.
std::optional<Vec3> pickInScene(TransferFunctionCache& tables, const Scene& scene, QPointF pixel);

// Picks off the GUI thread, one at a time: a pick asked for while one runs
// waits, and only the newest waiting one runs. The min/max blocks are built
// on the first pick (a second for a large study), then a pick is one ray.
class VolumePicker : public QObject {
    Q_OBJECT
  public:
    explicit VolumePicker(QObject* parent = nullptr);
    ~VolumePicker() override;

    void setVolume(std::shared_ptr<const Volume> volume);
    void pick(const Scene& scene, QPointF pixel);

  signals:
    // Emitted on the GUI thread, once per pick that ran.
    void picked(std::optional<fovea::Vec3> point);

  private:
    void start(const Scene& scene, QPointF pixel);

    std::shared_ptr<TransferFunctionCache> m_tables;
    QFutureWatcher<std::optional<Vec3>>* m_watcher;
    std::optional<std::pair<Scene, QPointF>> m_pending;
    int m_generation = 0, m_runningGeneration = 0; // a new volume drops the old one's answers
};

} // namespace fovea
