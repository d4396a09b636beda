#pragma once

#include "CpuSceneRenderer.h"
#include "Scene.h"

#include <QFutureWatcher>
#include <QImage>
#include <QObject>

#include <atomic>
#include <memory>
#include <optional>

namespace fovea {

// Decides when frames are rendered and keeps the GUI thread free. At this
// stage it runs the CPU pass over the whole view on a worker thread; a newer
// request cancels the frame in flight and only the latest scene is rendered.
// (The GPU context pass, the ROI and the cache come with the hybrid issue.)
class RenderController : public QObject {
    Q_OBJECT
  public:
    explicit RenderController(QObject* parent = nullptr);
    ~RenderController() override;

    // Takes the volume; building its min/max blocks happens on the worker.
    void setVolume(std::shared_ptr<const Volume> volume);
    bool hasVolume() const { return bool(m_volume); }
    Camera defaultCamera(const Scene& scene) const;
    void requestFrame(const Scene& scene);
    bool isBusy() const { return m_watcher.isRunning(); }
    int framesRendered() const { return m_framesRendered; }

  signals:
    void frameReady(const QImage& frame, double milliseconds, qint64 samples);

  private:
    void startNext();
    void onFinished();

    struct Result {
        QImage image;
        double ms = 0;
        qint64 samples = 0;
        bool cancelled = false;
    };

    std::shared_ptr<const Volume> m_volume;
    std::shared_ptr<CpuSceneRenderer> m_renderer;
    std::optional<Scene> m_pending;
    std::shared_ptr<std::atomic<bool>> m_cancel;
    QFutureWatcher<Result> m_watcher;
    int m_framesRendered = 0;
};

} // namespace fovea
