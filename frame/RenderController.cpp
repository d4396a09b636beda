#include "RenderController.h"

#include "CpuSceneRenderer.h"
#include "TransferFunctionCache.h"

#include <algorithm>
#include <cmath>

namespace fovea {
namespace {

constexpr size_t HistoryLength = 240;
constexpr qint64 RefinementFrameMs = 33; // refinement tiles show at about 30 fps

double msSince(const QElapsedTimer& t) { return double(t.nsecsElapsed()) / 1e6; }

} // namespace

struct RenderController::CpuJob {
    Scene scene;
    CpuWork work;
    QElapsedTimer frameWall; // the frame's clock, read on the pool thread
    std::function<void()> startHook;
};

struct RenderController::CpuResult {
    CpuJob job;
    std::vector<uint8_t> rgba; // view-sized
    double ms = 0, startMs = 0, endMs = 0;
    int64_t pixels = 0;
    bool cancelled = false;
    QString error; // what stopped the job, for renderError; its pixels are not used
};

RenderController::RenderController(QObject* parent) : QObject(parent) {
    connect(&m_context, &ContextPassDriver::built, this, [this](double scale, Dims dims, const QString& gpu) {
        emit contextReady(scale, dims, gpu);
        onContextBuilt();
    });
    connect(&m_context, &ContextPassDriver::buildStopped, this, &RenderController::emitIdleIfDone);
    connect(&m_context, &ContextPassDriver::progress, this, &RenderController::contextProgress);
    connect(&m_context, &ContextPassDriver::renderError, this, &RenderController::renderError);
    connect(&m_context, &ContextPassDriver::passFinished, this, &RenderController::onContextPass);
}

RenderController::~RenderController() { stopAll(); }

void RenderController::stopAll() {
    if (m_cancel)
        m_cancel->store(true);
    m_cpuPool.wait();
    ++m_cpuGeneration; // its queued end is ignored
    m_cpuInFlight = false;
    m_frame = {};
    m_pending.reset();
}

void RenderController::setVolume(std::shared_ptr<const Volume> volume) {
    stopAll();
    m_volume = std::move(volume);
    m_context.reset(m_volume);
    m_tables = std::make_shared<TransferFunctionCache>(m_volume);
    m_latest.reset();
    m_cpuPixelsTotal = 0;
    m_refinedTiles = 0;
    m_history.clear();
    m_planner = std::make_unique<FramePlanner>(m_volume, m_context.glLimits());
}

Camera RenderController::defaultCamera(const Scene& scene) const { return fovea::defaultCamera(scene, *m_volume); }

const FullResolutionCache& RenderController::cache() const {
    static const FullResolutionCache empty;
    return m_planner ? m_planner->cache() : empty;
}

bool RenderController::isBusy() const { return m_frame.active || m_cpuInFlight || m_context.building(); }

PlanOptions RenderController::planOptions() const {
    PlanOptions o;
    o.interacting = m_interacting;
    o.keepFullResolution = m_keepFullResolution;
    o.lastFullCpuMs = m_lastFullCpuMs;
    return o;
}

void RenderController::renderLatestAgain() {
    if (m_frame.active) { // after the frame in flight
        m_restartView = true;
        m_pending = m_latest;
    } else {
        m_planner->forgetShown();
        requestFrame(*m_latest);
    }
}

void RenderController::setKeepFullResolution(bool keep) {
    m_keepFullResolution = keep;
    if (!keep && m_latest)
        renderLatestAgain();
}

void RenderController::setProgressiveRefinement(bool on) {
    m_refine = on;
    if (on && m_planner && !m_frame.active && !m_pending)
        continueAfterFrame();
}

void RenderController::setInteracting(bool interacting) {
    if (interacting == m_interacting)
        return;
    m_interacting = interacting;
    if (interacting || !m_latest)
        return;
    if (m_latest->mode == RenderMode::Cpu)
        requestFrame(*m_latest); // the drag is over: full quality
    else if (!m_frame.active && !m_pending)
        continueAfterFrame(); // and refinement goes on
}

void RenderController::requestFrame(const Scene& scene) {
    if (!m_planner || scene.viewportWidth < 1 || scene.viewportHeight < 1)
        return;
    m_latest = scene;
    if (m_frame.active || m_cpuInFlight) {
        // Work for another view, sampling or lens is stale; a moved ROI lets
        // the job finish, since its pixels stay valid for the cache. During a
        // drag the frame in flight finishes whole: cancelled ROI jobs would
        // have taken the cores from the GL pass beside them for nothing, and
        // the drag would show fewer frames (docs/DESIGN.md, "Concurrent passes").
        const std::optional<Scene>& shown = m_planner->shown();
        const bool stale = !shown || Staleness::between(FrameKeys::of(*shown), FrameKeys::of(scene)).pixels();
        const bool refining = m_frame.times.refinement;
        if (stale && m_cancel && (refining || !m_interacting))
            m_cancel->store(true);
        m_pending = scene;
        return;
    }
    startFrame(scene);
}

void RenderController::startFrame(const Scene& scene) {
    const FramePlan plan = m_planner->plan(scene, planOptions());
    m_frame = {};
    m_frame.active = true;
    m_frame.wall.start();
    m_frame.times.roiFraction = plan.roiFraction;
    m_frame.waitForCpu = plan.waitForCpu;
    // The context shows once it is built for the budget (onContextBuilt).
    const bool contextReady = plan.contextPass && m_context.hasGl() && m_context.readyFor(plan.contextBudgetBytes);
    m_starting = true;
    // The serial baseline waits for the GL pass before the CPU starts; the
    // concurrent frame starts the CPU first, since it needs nothing from the GPU.
    if (contextReady && !m_concurrent)
        issueContext(plan);
    if (!plan.cpu.rects.empty())
        startCpu(scene, plan.cpu);
    if (contextReady && m_concurrent)
        issueContext(plan);
    m_starting = false;
    finishFrameIfDone();
}

void RenderController::onContextBuilt() {
    if (!m_latest) {
        emitIdleIfDone();
        return;
    }
    renderLatestAgain(); // the context image is new: everything is stale
}

void RenderController::issueContext(const FramePlan& plan) {
    m_frame.contextPending = true;
    m_frame.contextStartMs = msSince(m_frame.wall);
    if (!m_context.issue(*m_planner->shown(), *m_volume, plan.contextSettings, !m_concurrent))
        m_frame.contextPending = false;
}

void RenderController::onContextPass(const QImage& image, double ms) {
    m_frame.contextPending = false;
    m_frame.contextEndMs = msSince(m_frame.wall);
    m_frame.times.contextMs = ms;
    if (!image.isNull())
        m_planner->setContextImage(image);
    emit contextPassFinished();
    finishFrameIfDone();
}

void RenderController::startCpu(const Scene& scene, const CpuWork& work) {
    auto job = std::make_shared<CpuJob>(CpuJob{scene, work, m_frame.wall, m_cpuStartHook});
    m_cancel = std::make_shared<std::atomic<bool>>(false);
    auto cancel = m_cancel;
    auto tables = m_tables;
    auto result = std::make_shared<CpuResult>();
    m_cpuInFlight = true;
    m_frame.cpuPending = true;
    const int generation = ++m_cpuGeneration;
    m_cpuPool.start(
        [job, cancel, tables, result] {
            result->job = *job;
            // Nothing may escape a pool thread: a failure becomes the result's error.
            try {
                renderCpuJob(*tables, *job, *cancel, *result);
            } catch (const std::bad_alloc&) {
                result->error = tr("The CPU pass ran out of memory");
            } catch (const std::exception& e) {
                result->error = tr("The CPU pass failed: %1").arg(QString::fromUtf8(e.what()));
            } catch (...) {
                result->error = tr("The CPU pass failed");
            }
        },
        [this, generation, result] {
            if (generation == m_cpuGeneration)
                onCpuFinished(result);
        });
}

void RenderController::renderCpuJob(TransferFunctionCache& tables, const CpuJob& job, const std::atomic<bool>& cancel,
                                    CpuResult& result) {
    result.startMs = msSince(job.frameWall);
    if (job.startHook)
        job.startHook();
    QElapsedTimer timer;
    timer.start();
    const Scene& s = job.scene;
    result.rgba.assign(size_t(s.viewportWidth) * size_t(s.viewportHeight) * 4, 0);
    result.cancelled = castCpuWork(tables, s, job.work, result.rgba.data(), &cancel).cancelled;
    result.pixels = job.work.pixels();
    result.ms = double(timer.nsecsElapsed()) / 1e6;
    result.endMs = msSince(job.frameWall);
}

void RenderController::onCpuFinished(const std::shared_ptr<CpuResult>& result) {
    m_cpuInFlight = false;
    m_frame.cpuPending = false;
    m_frame.cpuStartMs = result->startMs;
    m_frame.cpuEndMs = result->endMs;
    const CpuJob& job = result->job;
    if (!result->error.isEmpty()) {
        // Reported once; the same request is not retried (it would fail
        // again), only a newer one, and refinement waits for it.
        emit renderError(result->error);
        m_refineHalted = true;
    } else if (!result->cancelled && m_planner->isCurrent(job.scene)) {
        const int64_t stride = int64_t(job.scene.viewportWidth) * 4;
        m_planner->store(job.work, result->rgba.data(), stride);
        m_cpuPixelsTotal += result->pixels;
        m_frame.cpuStored = true;
        if (job.work.kind == CpuWork::Kind::Refinement) {
            ++m_refinedTiles;
        } else {
            m_frame.times.roiMs = result->ms;
            m_frame.times.cpuPixels = result->pixels;
            if (job.scene.mode == RenderMode::Cpu && job.work.kind == CpuWork::Kind::Roi)
                m_lastFullCpuMs = result->ms;
        }
    }
    finishFrameIfDone();
}

void RenderController::finishFrameIfDone() {
    if (!m_frame.active || m_starting || m_frame.contextPending || m_frame.cpuPending)
        return;
    bool show = true;
    if (m_frame.times.refinement)
        show = m_frame.cpuStored && (m_planner->complete() || !m_sinceRefinementFrame.isValid() ||
                                     m_sinceRefinementFrame.elapsed() >= RefinementFrameMs);
    else if (m_frame.waitForCpu)
        show = m_frame.cpuStored; // a CPU-only frame without its pixels would flicker
    if (show) {
        FrameTimes& times = m_frame.times;
        QElapsedTimer composeTimer;
        composeTimer.start();
        const QImage frame = m_planner->compose();
        times.composeMs = msSince(composeTimer);
        times.totalMs = msSince(m_frame.wall);
        if (std::isfinite(times.contextMs) && m_frame.cpuEndMs > 0)
            times.overlapMs = std::max(0.0, std::min(m_frame.contextEndMs, m_frame.cpuEndMs) -
                                                std::max(m_frame.contextStartMs, m_frame.cpuStartMs));
        ++m_framesRendered;
        if (times.refinement) {
            m_sinceRefinementFrame.start();
        } else {
            m_history.push_back(times);
            while (m_history.size() > HistoryLength)
                m_history.pop_front();
        }
        emit frameReady(frame, times);
    }
    m_frame.active = false;
    continueAfterFrame();
}

void RenderController::continueAfterFrame() {
    if (m_pending) {
        const Scene next = *m_pending;
        m_pending.reset();
        m_refineHalted = false;
        if (m_restartView) {
            m_restartView = false;
            m_planner->forgetShown();
        }
        startFrame(next);
        return;
    }
    if (m_refine && m_keepFullResolution && !m_interacting && !m_refineHalted && !m_cpuInFlight) {
        if (std::optional<CpuWork> work = m_planner->nextRefinement()) {
            m_frame = {};
            m_frame.active = true;
            m_frame.wall.start();
            m_frame.times.refinement = true;
            startCpu(*m_planner->shown(), *work);
            return;
        }
    }
    emitIdleIfDone();
}

void RenderController::emitIdleIfDone() {
    if (!isBusy() && !m_pending)
        emit idle();
}

} // namespace fovea
