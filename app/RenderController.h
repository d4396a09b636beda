#pragma once

#include "ContextPass.h"
#include "CpuRayCaster.h"
#include "FullResolutionCache.h"
#include "Scene.h"

#include <QElapsedTimer>
#include <QFutureWatcher>
#include <QImage>
#include <QObject>

#include <atomic>
#include <limits>
#include <deque>
#include <functional>
#include <memory>
#include <optional>

namespace fovea {

// Runs GL work with the view's context current (VolumeView implements it;
// tests may use an offscreen context).
class GlRunner {
  public:
    virtual ~GlRunner() = default;
    // False when there is no usable GL context.
    virtual bool runInContext(const std::function<void()>& work) = 0;
};

// One composed frame's cost; a part the mode does not have is NaN.
struct FrameTimes {
    double contextMs = std::numeric_limits<double>::quiet_NaN();
    double roiMs = std::numeric_limits<double>::quiet_NaN();
    double roiFraction = 0;   // ROI area / view area
    int64_t cpuPixels = 0;    // pixels the CPU pass computed for this frame
};

// The hybrid frame of DESIGN.md. Per request it works out what is stale:
// camera, viewport, primary TF or sampling → a new context image from the
// GPU and an empty full-resolution cache; ROI → only the ROI pixels the
// cache lacks, on the render thread pool; lens TF or oversampling → the ROI
// only. CPU work in flight is cancelled when a newer request makes it stale.
// Composes context + cached pixels (+ lens pixels inside the ROI).
class RenderController : public QObject {
    Q_OBJECT
  public:
    explicit RenderController(QObject* parent = nullptr);
    ~RenderController() override;

    void setGlRunner(GlRunner* runner) { m_gl = runner; }
    // Takes the volume; the context volume is built in the background.
    void setVolume(std::shared_ptr<const Volume> volume);
    bool hasVolume() const { return bool(m_volume); }
    const std::shared_ptr<const Volume>& volume() const { return m_volume; }
    Camera defaultCamera(const Scene& scene) const;
    void requestFrame(const Scene& scene);
    // Off: the full-resolution pixels are only the current ROI's.
    void setKeepFullResolution(bool keep);
    // CPU-only mode: a coarser step while the user drags, full quality after.
    void setInteracting(bool interacting);

    bool isBusy() const { return m_cpuInFlight || m_contextBuilding; }
    int framesRendered() const { return m_framesRendered; }
    int64_t cpuPixelsRendered() const { return m_cpuPixelsTotal; } // since the volume was set
    const FullResolutionCache& cache() const { return m_cache; }
    QImage contextImage() const { return m_contextImage; }
    std::optional<ContextScale> contextScale() const;
    const std::deque<FrameTimes>& history() const { return m_history; }

  signals:
    void frameReady(const QImage& frame, const fovea::FrameTimes& times);
    void contextReady(double scale, fovea::Dims dims, const QString& renderer);
    // The context volume is being downsampled: the fraction done.
    void contextProgress(double done);
    void renderError(const QString& message);
    // Nothing is running or waiting: the last requested frame is complete.
    void idle();

  private:
    struct CpuJob;
    struct CpuResult;
    struct CpuState;
    // Runs on a pool thread; may throw (startCpu catches everything).
    static void renderCpuJob(CpuState& state, const CpuJob& job, const std::atomic<bool>& cancel, CpuResult& result);
    struct Staleness {
        bool view = false, lens = false;
    };
    Staleness compare(const Scene& next) const;
    void startContextBuild(double budgetMiB);
    void renderContext(const Scene& scene, FrameTimes& times);
    void startCpu(const Scene& scene, FrameTimes times);
    void onCpuFinished();
    void compose(const Scene& scene, const FrameTimes& times);
    void emitIdleIfDone();
    std::vector<PixelRect> cpuRects(const Scene& scene) const;
    RayCastSettings cpuSettings(const Scene& scene) const;
    bool lensActive(const Scene& scene) const;

    GlRunner* m_gl = nullptr;
    std::shared_ptr<const Volume> m_volume;
    std::shared_ptr<CpuState> m_cpu;
    std::unique_ptr<ContextPass> m_context;
    QFutureWatcher<bool> m_contextWatcher;
    bool m_contextBuilt = false;
    std::optional<double> m_builtBudgetMiB;
    QString m_glRenderer;
    int m_maxTexture3D = 2048;
    QImage m_contextImage;
    QImage m_lastCoarse; // CPU-only: the last drag frame, never cached

    std::optional<Scene> m_shown;     // the scene of the cache and context image
    std::optional<Scene> m_pending;   // a newer scene waiting for the CPU
    std::optional<Scene> m_latest;    // the last scene asked for
    FullResolutionCache m_cache, m_lensCache;
    QFutureWatcher<std::shared_ptr<CpuResult>> m_cpuWatcher;
    std::shared_ptr<std::atomic<bool>> m_cancel;
    bool m_keepFullResolution = true;
    // Set until the watcher's finished() arrives: isRunning() turns false
    // before that, and a new setFuture() then would drop the result.
    bool m_cpuInFlight = false, m_contextBuilding = false;
    bool m_interacting = false;
    double m_lastFullCpuMs = 0;
    int m_framesRendered = 0;
    int64_t m_cpuPixelsTotal = 0;
    std::deque<FrameTimes> m_history;
};

} // namespace fovea
