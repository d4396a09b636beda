#pragma once

#include "ContextPassDriver.h"
#include "FramePlanner.h"
#include "PoolHandOff.h"
#include "Scene.h"

#include <QElapsedTimer>
#include <QImage>
#include <QObject>

#include <atomic>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <optional>

namespace fovea {

class TransferFunctionCache;

// One composed frame's cost; a part the mode does not have is NaN.
struct FrameTimes {
    double contextMs = std::numeric_limits<double>::quiet_NaN();
    double roiMs = std::numeric_limits<double>::quiet_NaN();
    double composeMs = std::numeric_limits<double>::quiet_NaN();
    double totalMs = std::numeric_limits<double>::quiet_NaN(); // wall time, request to frame
    double overlapMs = 0;     // the time both passes ran at once
    double roiFraction = 0;   // ROI area / view area
    int64_t cpuPixels = 0;    // pixels the CPU pass computed for this frame
    bool refinement = false;  // a refinement tile outside the ROI, not a requested frame
};

// The threads and signals of the hybrid frame (docs/DESIGN.md, "Concurrent
// passes"); what to render is the FramePlanner's. Per frame the CPU job
// starts first on the render pool, the GL pass is issued behind a fence
// that the event loop polls, and the frame is composed when both are done.
// While the camera stands still, refinement tiles fill the rest of the view
// at full resolution. A newer request cancels CPU work it makes stale.
class RenderController : public QObject {
    Q_OBJECT
  public:
    explicit RenderController(QObject* parent = nullptr);
    ~RenderController() override;

    void setGlRunner(GlRunner* runner) { m_context.setGlRunner(runner); }
    // Takes the volume; the context volume is built in the background.
    void setVolume(std::shared_ptr<const Volume> volume);
    bool hasVolume() const { return bool(m_volume); }
    const std::shared_ptr<const Volume>& volume() const { return m_volume; }
    Camera defaultCamera(const Scene& scene) const;
    void requestFrame(const Scene& scene);
    // Off: the full-resolution pixels are only the current ROI's.
    void setKeepFullResolution(bool keep);
    // On: idle CPU time fills the view outside the ROI at full resolution.
    void setProgressiveRefinement(bool on);
    bool progressiveRefinement() const { return m_refine; }
    // Off: the context pass is waited for before the CPU job starts (the
    // serial frame, kept as the bench's baseline).
    void setConcurrentPasses(bool concurrent) { m_concurrent = concurrent; }
    // ContextPassDriver::setBandTargetMs (the bench compares).
    void setContextBandTargetMs(double ms) { m_context.setBandTargetMs(ms); }
    // CPU-only mode: a coarser step while the user drags, full quality after.
    // Refinement waits while the user drags.
    void setInteracting(bool interacting);

    bool isBusy() const;
    int framesRendered() const { return m_framesRendered; }
    int64_t cpuPixelsRendered() const { return m_cpuPixelsTotal; } // since the volume was set
    int refinementTilesRendered() const { return m_refinedTiles; }
    const FullResolutionCache& cache() const;
    // The GPU's picture of the view shown (null until its pass is done).
    QImage contextImage() const { return m_planner ? m_planner->contextImage() : QImage(); }
    std::optional<ContextScale> contextScale() const { return m_context.scale(); }
    // The GPU the context pass runs on (empty before a volume is set).
    QString glRenderer() const { return m_context.glLimits().renderer; }
    const std::deque<FrameTimes>& history() const { return m_history; }
    // Tests: runs on the pool thread as each CPU job begins.
    void setCpuJobStartHook(std::function<void()> hook) { m_cpuStartHook = std::move(hook); }

  signals:
    void frameReady(const QImage& frame, const fovea::FrameTimes& times);
    void contextReady(double scale, fovea::Dims dims, const QString& renderer);
    // The context volume is being downsampled: the fraction done.
    void contextProgress(double done);
    // The GL pass of a frame is complete (its fence signalled).
    void contextPassFinished();
    void renderError(const QString& message);
    // Nothing is running or waiting: the last requested frame is complete.
    void idle();

  private:
    struct CpuJob;
    struct CpuResult;
    struct Frame {
        bool active = false, contextPending = false, cpuPending = false;
        bool waitForCpu = false, cpuStored = false;
        QElapsedTimer wall;
        double cpuStartMs = 0, cpuEndMs = 0, contextStartMs = 0, contextEndMs = 0;
        FrameTimes times;
    };
    static void renderCpuJob(TransferFunctionCache& tables, const CpuJob& job, const std::atomic<bool>& cancel,
                             CpuResult& result);
    void startFrame(const Scene& scene);
    void onContextBuilt();
    // Everything stale: the last request again from nothing.
    void renderLatestAgain();
    void issueContext(const FramePlan& plan);
    void onContextPass(const QImage& image, double ms);
    void startCpu(const Scene& scene, const CpuWork& work);
    void onCpuFinished(const std::shared_ptr<CpuResult>& result);
    void finishFrameIfDone();
    void continueAfterFrame();
    void emitIdleIfDone();
    void stopAll();
    PlanOptions planOptions() const;

    ContextPassDriver m_context{this};
    std::shared_ptr<const Volume> m_volume;
    std::unique_ptr<FramePlanner> m_planner;
    std::shared_ptr<TransferFunctionCache> m_tables;
    PoolHandOff m_cpuPool{this};
    std::shared_ptr<std::atomic<bool>> m_cancel;
    int m_cpuGeneration = 0;
    bool m_cpuInFlight = false;
    bool m_starting = false; // inside startFrame: the frame is not complete yet
    Frame m_frame;

    std::optional<Scene> m_pending; // a newer scene waiting for the frame in flight
    std::optional<Scene> m_latest;  // the last scene asked for
    bool m_keepFullResolution = true, m_refine = false, m_concurrent = true, m_interacting = false;
    bool m_restartView = false;  // the next frame renders everything again (a new context volume)
    bool m_refineHalted = false; // a CPU job failed: no refinement until a new request
    double m_lastFullCpuMs = 0;
    QElapsedTimer m_sinceRefinementFrame;
    int m_framesRendered = 0, m_refinedTiles = 0;
    int64_t m_cpuPixelsTotal = 0;
    std::deque<FrameTimes> m_history;
    std::function<void()> m_cpuStartHook;
};

} // namespace fovea
