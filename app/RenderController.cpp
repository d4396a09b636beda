#include "RenderController.h"

#include <QElapsedTimer>
#include <QtConcurrent/QtConcurrentRun>

namespace fovea {

RenderController::RenderController(QObject* parent) : QObject(parent) {
    connect(&m_watcher, &QFutureWatcher<Result>::finished, this, &RenderController::onFinished);
}

RenderController::~RenderController() {
    if (m_cancel)
        m_cancel->store(true);
    m_watcher.waitForFinished();
}

void RenderController::setVolume(std::shared_ptr<const Volume> volume) {
    if (m_cancel)
        m_cancel->store(true);
    m_watcher.waitForFinished();
    m_volume = std::move(volume);
    m_renderer.reset();
}

Camera RenderController::defaultCamera(const Scene& scene) const { return fovea::defaultCamera(scene, *m_volume); }

void RenderController::requestFrame(const Scene& scene) {
    if (!m_volume)
        return;
    m_pending = scene;
    if (m_watcher.isRunning()) {
        m_cancel->store(true); // the newer scene replaces the frame in flight
        return;
    }
    startNext();
}

void RenderController::startNext() {
    if (!m_pending)
        return;
    const Scene scene = *m_pending;
    m_pending.reset();
    m_cancel = std::make_shared<std::atomic<bool>>(false);
    auto cancel = m_cancel;
    auto volume = m_volume;
    if (!m_renderer)
        m_renderer = std::make_shared<CpuSceneRenderer>(volume);
    auto renderer = m_renderer;
    m_watcher.setFuture(QtConcurrent::run([renderer, scene, cancel]() {
        QElapsedTimer timer;
        timer.start();
        CpuSceneRenderer::Frame frame = renderer->render(scene, cancel.get());
        return Result{frame.image, double(timer.nsecsElapsed()) / 1e6, qint64(frame.stats.samples),
                      frame.stats.cancelled};
    }));
}

void RenderController::onFinished() {
    const Result result = m_watcher.result();
    if (!result.cancelled && !m_pending) {
        ++m_framesRendered;
        emit frameReady(result.image, result.ms, result.samples);
    }
    startNext();
}

} // namespace fovea
