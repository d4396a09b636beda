#include "ContextPassDriver.h"

#include "CpuSceneRenderer.h"

namespace fovea {
namespace {

constexpr int FencePollMs = 1;
constexpr uint64_t OneSecondNs = 1'000'000'000;
constexpr int DefaultMaxTexture3D = 2048;

} // namespace

ContextPassDriver::ContextPassDriver(QObject* parent) : QObject(parent) {
    m_fencePoll.setInterval(FencePollMs);
    connect(&m_fencePoll, &QTimer::timeout, this, [this] { poll(0); });
}

ContextPassDriver::~ContextPassDriver() {
    stop();
    if (m_pass && m_gl)
        m_gl->runInContext([this] { m_pass.reset(); });
}

void ContextPassDriver::stop() {
    if (m_cancel)
        m_cancel->store(true);
    m_pool.wait();
    ++m_generation; // a queued end of that build is ignored
    m_building = false;
    if (m_inFlight && m_pass && m_gl)
        m_gl->runInContext([this] {
            try {
                m_pass->finished(OneSecondNs);
            } catch (const std::exception&) { // the frame is dropped either way
            }
        });
    m_inFlight = false;
    m_fencePoll.stop();
}

void ContextPassDriver::reset(std::shared_ptr<const Volume> volume) {
    stop();
    if (m_pass && m_gl)
        m_gl->runInContext([this] { m_pass.reset(); });
    m_pass.reset();
    m_volume = std::move(volume);
    m_built = false;
    m_budget.reset();
    m_limits = {};
    if (m_gl)
        m_gl->runInContext([this] { m_limits = queryGlLimits(); });
    if (m_limits.maxTexture3D <= 0)
        m_limits.maxTexture3D = DefaultMaxTexture3D;
}

std::optional<ContextScale> ContextPassDriver::scale() const {
    if (!m_built || !m_pass)
        return std::nullopt;
    return m_pass->scale();
}

bool ContextPassDriver::readyFor(int64_t budgetBytes) {
    if (m_budget == budgetBytes)
        return m_built;
    stop();
    if (m_pass && m_gl)
        m_gl->runInContext([this] { m_pass->contextLost(); }); // its GL copy is about to change
    if (!m_pass)
        m_pass = std::make_unique<ContextPass>(m_volume);
    m_built = false;
    m_budget = budgetBytes;
    m_building = true;
    m_cancel = std::make_shared<std::atomic<bool>>(false);
    ContextPass* pass = m_pass.get();
    const int maxTexture = m_limits.maxTexture3D;
    auto cancel = m_cancel;
    // Progress crosses to the GUI thread as a queued call; stop() waits for
    // the build, so `this` outlives every one of them.
    auto reportProgress = [this](double done) {
        QMetaObject::invokeMethod(this, [this, done] { emit progress(done); }, Qt::QueuedConnection);
    };
    struct Outcome {
        bool built = false;
        QString error;
    };
    auto outcome = std::make_shared<Outcome>();
    const int generation = m_generation;
    m_pool.start(
        [pass, budgetBytes, maxTexture, cancel, reportProgress, outcome] {
            // Nothing may escape a pool thread: a failure becomes the outcome's error.
            try {
                outcome->built = pass->build(budgetBytes, maxTexture, cancel.get(), reportProgress);
            } catch (const std::bad_alloc&) {
                outcome->error = tr("out of memory");
            } catch (const std::exception& e) {
                outcome->error = QString::fromUtf8(e.what());
            } catch (...) {
                outcome->error = tr("an unknown error");
            }
        },
        [this, generation, outcome] {
            if (generation == m_generation)
                onBuilt(outcome->built, outcome->error);
        });
    return false;
}

void ContextPassDriver::onBuilt(bool built, const QString& error) {
    m_building = false;
    m_built = built && error.isEmpty();
    if (!error.isEmpty())
        emit renderError(tr("The context volume for the GPU could not be built: %1").arg(error));
    if (m_built) {
        const ContextScale s = m_pass->scale();
        emit this->built(s.factor, s.dims, m_limits.renderer);
    } else {
        emit buildStopped();
    }
}

bool ContextPassDriver::issue(const Scene& scene, const Volume& volume, const RayCastSettings& settings, bool wait) {
    const Camera camera = sceneCamera(scene, volume);
    QString error;
    const bool ran = m_gl && m_built && m_gl->runInContext([&] {
        try {
            m_pass->setTransferFunction(scene.tf);
            m_pass->issue(camera, scene.viewportWidth, scene.viewportHeight, settings);
        } catch (const std::exception& e) {
            error = QString::fromUtf8(e.what());
        }
    });
    if (!ran && error.isEmpty())
        error = tr("no OpenGL context for the GPU pass");
    if (!error.isEmpty()) {
        emit renderError(error);
        return false;
    }
    m_inFlight = true;
    if (wait)
        while (!poll(OneSecondNs)) {
        }
    else
        m_fencePoll.start();
    return true;
}

bool ContextPassDriver::poll(uint64_t timeoutNs) {
    if (!m_inFlight)
        return true;
    bool done = false;
    QImage image;
    double ms = 0;
    QString error;
    const bool ran = m_gl->runInContext([&] {
        try {
            done = m_pass->finished(timeoutNs);
            if (done) {
                image = m_pass->readFrame();
                ms = m_pass->lastFrameMs();
            }
        } catch (const std::exception& e) {
            error = QString::fromUtf8(e.what());
        }
    });
    if (!ran)
        error = tr("the OpenGL context went away during the GPU pass");
    if (!done && error.isEmpty())
        return false;
    m_fencePoll.stop();
    m_inFlight = false;
    if (!error.isEmpty()) {
        emit renderError(error);
        image = QImage();
    }
    emit passFinished(image, ms);
    return true;
}

} // namespace fovea
