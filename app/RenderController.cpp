#include "RenderController.h"

#include "ContextBudget.h"
#include "CpuSceneRenderer.h"

#include <QtConcurrent/QtConcurrentRun>

#include <cmath>

namespace fovea {
namespace {

constexpr size_t HistoryLength = 240;
constexpr double InteractiveTargetMs = 80; // CPU-only drags aim for about 12 fps

QImage filled(int width, int height, Rgb background) {
    QImage image(width, height, QImage::Format_RGBA8888);
    image.fill(QColor::fromRgbF(float(background.r), float(background.g), float(background.b)));
    return image;
}

bool sameView(const Scene& a, const Scene& b) {
    const bool cpuOnly = a.mode == RenderMode::Cpu;
    return a.volume == b.volume && a.viewportWidth == b.viewportWidth && a.viewportHeight == b.viewportHeight &&
           a.camera == b.camera && a.tf == b.tf && a.mode == b.mode && a.sampleDistance == b.sampleDistance &&
           a.opacityUnitDistance == b.opacityUnitDistance && a.background == b.background &&
           a.vramBudgetMiB == b.vramBudgetMiB &&
           // In CPU-only mode oversampling applies to the whole view.
           (!cpuOnly || (a.raysPerPixel == b.raysPerPixel && a.stepFactor == b.stepFactor));
}

bool sameLens(const Scene& a, const Scene& b) {
    return a.lensTf == b.lensTf && a.raysPerPixel == b.raysPerPixel && a.stepFactor == b.stepFactor;
}

} // namespace

// The CPU pass's per-volume and per-TF state, used by one job at a time.
struct RenderController::CpuState {
    explicit CpuState(std::shared_ptr<const Volume> v) : volume(std::move(v)) {}
    std::shared_ptr<const Volume> volume;
    std::optional<MinMaxBlocks> blocks;
    struct Prepared {
        std::optional<TransferFunction> tf;
        std::unique_ptr<PreparedTransferFunction> table;
    } primary, lens;

    const PreparedTransferFunction& prepare(Prepared& slot, const TransferFunction& tf) {
        if (!blocks)
            blocks.emplace(*volume);
        if (!slot.table || slot.tf != tf) {
            slot.table = std::make_unique<PreparedTransferFunction>(tf, *volume, *blocks);
            slot.tf = tf;
        }
        return *slot.table;
    }
};

struct RenderController::CpuJob {
    Scene scene;
    std::vector<PixelRect> rects;
    RayCastSettings settings;
    bool lens = false, coarse = false;
};

struct RenderController::CpuResult {
    CpuJob job;
    std::vector<uint8_t> rgba; // view-sized
    double ms = 0;
    int64_t pixels = 0;
    bool cancelled = false;
    QString error; // what stopped the job, for renderError; its pixels are not used
    FrameTimes times;
};

RenderController::RenderController(QObject* parent) : QObject(parent) {
    connect(&m_cpuWatcher, &QFutureWatcher<std::shared_ptr<CpuResult>>::finished, this,
            &RenderController::onCpuFinished);
    connect(&m_contextWatcher, &QFutureWatcher<bool>::finished, this, [this] {
        m_contextBuilding = false;
        m_contextBuilt = m_contextWatcher.result();
        if (!m_contextBuilt || !m_latest)
            return;
        const ContextScale s = m_context->scale();
        emit contextReady(s.factor, s.dims, m_glRenderer);
        m_shown.reset(); // the context image is new: everything is stale
        requestFrame(*m_latest);
    });
}

RenderController::~RenderController() {
    if (m_cancel)
        m_cancel->store(true);
    m_cpuWatcher.waitForFinished();
    m_contextWatcher.waitForFinished();
    if (m_context && m_gl)
        m_gl->runInContext([this] { m_context.reset(); });
}

void RenderController::setVolume(std::shared_ptr<const Volume> volume) {
    if (m_cancel)
        m_cancel->store(true);
    m_cpuWatcher.waitForFinished();
    m_contextWatcher.waitForFinished();
    if (m_context && m_gl)
        m_gl->runInContext([this] { m_context.reset(); });
    m_context.reset();
    m_volume = std::move(volume);
    m_cpu = std::make_shared<CpuState>(m_volume);
    m_contextBuilt = false;
    m_builtBudgetMiB.reset();
    m_shown.reset();
    m_latest.reset();
    m_pending.reset();
    m_cpuPixelsTotal = 0;
    m_history.clear();
    if (m_gl)
        m_gl->runInContext([this] {
            const GlLimits limits = queryGlLimits();
            m_maxTexture3D = limits.maxTexture3D;
            m_glRenderer = limits.renderer;
        });
}

Camera RenderController::defaultCamera(const Scene& scene) const { return fovea::defaultCamera(scene, *m_volume); }

std::optional<ContextScale> RenderController::contextScale() const {
    if (!m_contextBuilt || !m_context)
        return std::nullopt;
    return m_context->scale();
}

void RenderController::setKeepFullResolution(bool keep) {
    m_keepFullResolution = keep;
    if (!keep && m_latest) {
        m_shown.reset();
        requestFrame(*m_latest);
    }
}

void RenderController::setInteracting(bool interacting) {
    if (interacting == m_interacting)
        return;
    m_interacting = interacting;
    if (!interacting && m_latest && m_latest->mode == RenderMode::Cpu)
        requestFrame(*m_latest); // the drag is over: full quality
}

bool RenderController::lensActive(const Scene& scene) const {
    return scene.mode == RenderMode::Hybrid && scene.lensTf && scene.roi;
}

void RenderController::startContextBuild(double budgetMiB) {
    m_contextWatcher.waitForFinished();
    if (m_context && m_gl)
        m_gl->runInContext([this] { m_context->contextLost(); }); // its GL copy is about to change
    if (!m_context)
        m_context = std::make_unique<ContextPass>(m_volume);
    m_contextBuilt = false;
    m_builtBudgetMiB = budgetMiB;
    ContextPass* pass = m_context.get();
    const int64_t bytes = int64_t(budgetMiB * double(1 << 20));
    const int maxTexture = m_maxTexture3D;
    m_contextBuilding = true;
    // Progress crosses to the GUI thread as a queued signal.
    auto progress = [this](double done) {
        QMetaObject::invokeMethod(this, [this, done] { emit contextProgress(done); }, Qt::QueuedConnection);
    };
    m_contextWatcher.setFuture(QtConcurrent::run([pass, bytes, maxTexture, progress] {
        try {
            return pass->build(bytes, maxTexture, nullptr, progress);
        } catch (...) { // nothing may escape a pool thread; the context then stays unbuilt
            return false;
        }
    }));
}

void RenderController::renderContext(const Scene& scene, FrameTimes& times) {
    m_contextImage = filled(scene.viewportWidth, scene.viewportHeight, scene.background);
    if (scene.mode == RenderMode::Cpu || !m_gl)
        return;
    GlLimits limits;
    limits.maxTexture3D = m_maxTexture3D;
    const double budgetMiB = double(sceneBudgetBytes(scene, limits)) / double(1 << 20);
    if (!m_builtBudgetMiB || *m_builtBudgetMiB != budgetMiB) {
        startContextBuild(budgetMiB);
        return; // the context shows once it is built
    }
    if (!m_contextBuilt)
        return;
    RayCastSettings settings = sceneSettings(scene, *m_volume);
    settings.raysPerPixel = 1;
    settings.stepFactor = 1;
    const Camera camera = sceneCamera(scene, *m_volume);
    QString error;
    const bool ran = m_gl->runInContext([&] {
        try {
            m_context->setTransferFunction(scene.tf);
            times.contextMs = m_context->render(camera, scene.viewportWidth, scene.viewportHeight, settings);
            m_contextImage = m_context->readFrame();
        } catch (const std::exception& e) {
            error = QString::fromUtf8(e.what());
        }
    });
    if (!ran)
        error = tr("no OpenGL context for the GPU pass");
    if (!error.isEmpty())
        emit renderError(error);
}

std::vector<PixelRect> RenderController::cpuRects(const Scene& scene) const {
    const PixelRect whole{0, 0, scene.viewportWidth, scene.viewportHeight};
    switch (scene.mode) {
    case RenderMode::Gpu:
        return {};
    case RenderMode::Cpu:
        return m_interacting ? std::vector<PixelRect>{whole} : m_cache.missing(whole);
    case RenderMode::Hybrid:
        if (!scene.roi)
            return {};
        return lensActive(scene) ? m_lensCache.missing(*scene.roi) : m_cache.missing(*scene.roi);
    }
    return {};
}

RayCastSettings RenderController::cpuSettings(const Scene& scene) const {
    RayCastSettings s = sceneSettings(scene, *m_volume);
    if (scene.mode == RenderMode::Cpu && m_interacting) {
        // Coarser while dragging, by as much as the last full frame needs to
        // hold about InteractiveTargetMs.
        const double factor = std::clamp(std::ceil(m_lastFullCpuMs / InteractiveTargetMs), 1.0, 4.0);
        s.sampleDistance *= factor;
        s.raysPerPixel = 1;
        s.stepFactor = 1;
    }
    return s;
}

void RenderController::requestFrame(const Scene& scene) {
    if (!m_volume || scene.viewportWidth < 1 || scene.viewportHeight < 1)
        return;
    m_latest = scene;
    if (m_cpuInFlight) {
        // Work for another view or lens is stale; a moved ROI lets the job
        // finish, since its pixels stay valid for the cache.
        if (m_shown && (!sameView(*m_shown, scene) || !sameLens(*m_shown, scene)))
            m_cancel->store(true);
        m_pending = scene;
        return;
    }
    FrameTimes times;
    const bool viewStale = !m_shown || !sameView(*m_shown, scene);
    if (viewStale) {
        m_cache.reset(scene.viewportWidth, scene.viewportHeight);
        m_lensCache.reset(scene.viewportWidth, scene.viewportHeight);
        renderContext(scene, times);
    } else if (!sameLens(*m_shown, scene)) {
        m_lensCache.reset(scene.viewportWidth, scene.viewportHeight);
        if (scene.roi && !scene.lensTf)
            m_cache.forget(*scene.roi); // oversampling changed: the ROI again
    }
    if (!m_keepFullResolution && m_shown && m_shown->roi != scene.roi)
        m_cache.reset(scene.viewportWidth, scene.viewportHeight);
    m_shown = scene;
    const int64_t viewPixels = int64_t(scene.viewportWidth) * scene.viewportHeight;
    times.roiFraction = scene.mode == RenderMode::Cpu ? 1.0
                        : scene.roi && scene.mode == RenderMode::Hybrid
                            ? double(clipToView(*scene.roi, scene.viewportWidth, scene.viewportHeight).area()) /
                                  double(viewPixels)
                            : 0.0;
    // CPU-only frames show when the CPU is done: an empty frame in between
    // would flicker. The other modes show the new context at once.
    if (scene.mode != RenderMode::Cpu || cpuRects(scene).empty())
        compose(scene, times);
    startCpu(scene, times);
    emitIdleIfDone();
}

void RenderController::emitIdleIfDone() {
    if (!isBusy() && !m_pending)
        emit idle();
}

void RenderController::startCpu(const Scene& scene, FrameTimes times) {
    CpuJob job{scene, cpuRects(scene), cpuSettings(scene), lensActive(scene),
               scene.mode == RenderMode::Cpu && m_interacting};
    if (job.rects.empty())
        return;
    m_cancel = std::make_shared<std::atomic<bool>>(false);
    auto cancel = m_cancel;
    auto state = m_cpu;
    m_cpuInFlight = true;
    m_cpuWatcher.setFuture(QtConcurrent::run([state, job, cancel, times]() {
        auto result = std::make_shared<CpuResult>();
        result->job = job;
        result->times = times;
        // Nothing may escape a pool thread: a failure becomes the result's error.
        try {
            renderCpuJob(*state, job, *cancel, *result);
        } catch (const std::bad_alloc&) {
            result->error = tr("The CPU pass ran out of memory");
        } catch (const std::exception& e) {
            result->error = tr("The CPU pass failed: %1").arg(QString::fromUtf8(e.what()));
        } catch (...) {
            result->error = tr("The CPU pass failed");
        }
        return result;
    }));
}

void RenderController::renderCpuJob(CpuState& state, const CpuJob& job, const std::atomic<bool>& cancel,
                                    CpuResult& result) {
    QElapsedTimer timer;
    timer.start();
    const Scene& s = job.scene;
    const PreparedTransferFunction& tf = state.prepare(job.lens ? state.lens : state.primary, job.lens ? *s.lensTf : s.tf);
    const int w = s.viewportWidth, h = s.viewportHeight;
    result.rgba.assign(size_t(w) * size_t(h) * 4, 0);
    const Camera camera = sceneCamera(s, *state.volume);
    CpuRayCaster caster(*state.volume, *state.blocks);
    for (const PixelRect& r : job.rects) {
        const RayCastStats stats =
            caster.render(camera, w, h, r, tf, job.settings, result.rgba.data(), int64_t(w) * 4, &cancel);
        result.pixels += r.area();
        if (stats.cancelled || cancel.load()) {
            result.cancelled = true;
            break;
        }
    }
    result.ms = double(timer.nsecsElapsed()) / 1e6;
}

void RenderController::onCpuFinished() {
    m_cpuInFlight = false;
    const std::shared_ptr<CpuResult> result = m_cpuWatcher.result();
    const CpuJob& job = result->job;
    if (!result->error.isEmpty()) {
        // Reported once; the same request is not retried (it would fail
        // again), only a newer one.
        emit renderError(result->error);
        if (m_pending) {
            const Scene next = *m_pending;
            m_pending.reset();
            requestFrame(next);
        } else {
            emitIdleIfDone();
        }
        return;
    }
    const bool current = m_shown && sameView(*m_shown, job.scene) && sameLens(*m_shown, job.scene);
    if (!result->cancelled && current) {
        m_cpuPixelsTotal += result->pixels;
        FrameTimes times = result->times;
        times.roiMs = result->ms;
        times.cpuPixels = result->pixels;
        const int64_t stride = int64_t(job.scene.viewportWidth) * 4;
        if (job.coarse) {
            m_lastCoarse = QImage(result->rgba.data(), job.scene.viewportWidth, job.scene.viewportHeight,
                                  QImage::Format_RGBA8888)
                               .copy();
        } else {
            m_lastCoarse = QImage();
            if (job.scene.mode == RenderMode::Cpu)
                m_lastFullCpuMs = result->ms;
            for (const PixelRect& r : job.rects)
                (job.lens ? m_lensCache : m_cache).store(result->rgba.data(), stride, r);
        }
        if (!m_pending)
            compose(*m_shown, times);
    }
    if (m_pending) {
        const Scene next = *m_pending;
        m_pending.reset();
        requestFrame(next);
    } else if (!current && m_latest) {
        m_shown.reset();
        requestFrame(*m_latest);
    } else {
        emitIdleIfDone();
    }
}

void RenderController::compose(const Scene& scene, const FrameTimes& times) {
    QImage frame = m_contextImage.size() == QSize(scene.viewportWidth, scene.viewportHeight)
                       ? m_contextImage.copy()
                       : filled(scene.viewportWidth, scene.viewportHeight, scene.background);
    if (!m_lastCoarse.isNull() && m_lastCoarse.size() == frame.size() && scene.mode == RenderMode::Cpu &&
        m_cache.heldPixels() == 0)
        frame = m_lastCoarse.copy();
    m_cache.drawOver(frame);
    if (lensActive(scene))
        m_lensCache.drawOver(frame, &*scene.roi);
    ++m_framesRendered;
    m_history.push_back(times);
    while (m_history.size() > HistoryLength)
        m_history.pop_front();
    emit frameReady(frame, times);
}

} // namespace fovea
