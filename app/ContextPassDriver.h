#pragma once

#include "ContextPass.h"
#include "PoolHandOff.h"
#include "Scene.h"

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
};

// The GPU half of the workstation's frame, for RenderController: builds the
// context volume on the render pool (cancellable, its progress and failures
// reported), and runs the context pass in the view's GL context behind a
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
    bool inFlight() const { return m_inFlight; }

  signals:
    void built(double scale, fovea::Dims dims, const QString& renderer);
    void buildStopped(); // it failed (renderError came first) or was cancelled
    void progress(double done);
    void passFinished(const QImage& image, double ms);
    void renderError(const QString& message);

  private:
    void stop();
    bool poll(uint64_t timeoutNs);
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
};

} // namespace fovea
