#pragma once

#include "ContextPass.h"
#include "PoolHandOff.h"
#include "Scene.h"

#include <QElapsedTimer>
#include <QImage>
#include <QObject>
#include <QTimer>

#include <atomic>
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
    // Why runInContext returned false, when the runner knows.
    virtual QString unavailableReason() const { return {}; }
};

// A GL context of the context pass's own on an offscreen surface, made on
// first use on the thread that calls it (the GUI thread). Its own context,
// not the view's: GL commands of one context run in order, so in the view's
// context every repaint of the view would wait behind the ray-cast in flight
// (measured on llvmpipe: a 220 ms gap in the event loop per frame, docs/DESIGN.md).
class OffscreenGlRunner : public GlRunner {
  public:
    OffscreenGlRunner();
    ~OffscreenGlRunner() override;
    // False when no GL 3.3 core context can be made here.
    bool runInContext(const std::function<void()>& work) override;
    QString unavailableReason() const override { return m_error; }

  private:
    std::unique_ptr<OffscreenGl> m_gl;
    QString m_error;
    bool m_tried = false;
};

// The GPU half of the workstation's frame, for RenderController: builds the
// context volume on the render pool (cancellable, its progress and failures
// reported) while the GUI thread uploads its slabs as they come, and runs the context pass in the view's GL context behind a
// fence that the event loop polls, so the GUI thread never waits for the GPU.
class ContextPassDriver : public QObject {
    Q_OBJECT
  public:
    explicit ContextPassDriver(QObject* parent = nullptr);
    ~ContextPassDriver() override;

    void setGlRunner(GlRunner* runner) { m_gl = runner; }
    bool hasGl() const { return m_gl != nullptr; }
    // Stops a build and a pass in flight, drops the context volume, and
    // learns what the GL context can hold.
    void reset(std::shared_ptr<const Volume> volume);
    const GlLimits& glLimits() const { return m_limits; }

    // Whether the context volume is built for `budgetBytes`; starts that
    // build (cancelling another) when it is not.
    bool readyFor(int64_t budgetBytes);
    bool building() const { return m_building; }
    std::optional<ContextScale> scale() const;

    // Issues the scene's context pass; `wait`: returns once it is done (the
    // serial baseline), else the fence is polled every millisecond. Either
    // way passFinished follows (or a renderError and passFinished with a
    // null image). False when nothing could be issued (error reported).
    bool issue(const Scene& scene, const Volume& volume, const RayCastSettings& settings, bool wait);
    // A pass slower than this is issued in bands of about this many ms
    // (judged by the last pass), two in flight; 0: one draw.
    void setBandTargetMs(double ms) { m_bandTargetMs = ms; }
    static constexpr double DefaultBandTargetMs = 40;

  signals:
    void built(double scale, fovea::Dims dims, const QString& renderer);
    void buildStopped(); // it failed (renderError came first) or was cancelled
    void progress(double done);
    void passFinished(const QImage& image, double ms);
    void renderError(const QString& message);

  private:
    Q_INVOKABLE void publishProgress();
    Q_INVOKABLE void uploadSlabs();
    void stop();
    bool poll(uint64_t timeoutNs);
    void issueBand();
    void onBuilt(bool built, const QString& error);

    GlRunner* m_gl = nullptr;
    std::shared_ptr<const Volume> m_volume;
    std::unique_ptr<ContextPass> m_pass;
    GlLimits m_limits;
    PoolHandOff m_pool{this};
    std::shared_ptr<std::atomic<bool>> m_cancel;
    int m_generation = 0;
    std::optional<int64_t> m_budget;
    bool m_built = false, m_building = false, m_inFlight = false;
    QTimer m_fencePoll;
    // The pass in flight, in bands of rows issued one after another: a GPU
    // runs one context's commands in order (and llvmpipe all contexts' on
    // one rasterizer), so the window's own drawing waits at most one band.
    struct Bands {
        Camera camera;
        int width = 0, height = 0, rows = 0, next = 0;
        RayCastSettings settings;
        QElapsedTimer clock;
    } m_bands;
    double m_lastPassMs = 0;
    std::atomic<double> m_progress{0};
    double m_bandTargetMs = DefaultBandTargetMs;
};

} // namespace fovea
