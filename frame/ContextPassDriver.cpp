#include "ContextPassDriver.h"

#include "CpuSceneRenderer.h"

#include <QOpenGLContext>

#include <algorithm>
#include <cmath>

namespace fovea {
namespace {

constexpr int FencePollMs = 1;
constexpr uint64_t OneSecondNs = 1'000'000'000;
constexpr int DefaultMaxTexture3D = 2048;
constexpr int MaxBands = 16;
constexpr int BandRowMultiple = 64;
// How far the context build may run ahead of its upload.
constexpr int64_t QueuedSlabBytes = int64_t(32) << 20;

} // namespace

OffscreenGlRunner::OffscreenGlRunner() = default;
OffscreenGlRunner::~OffscreenGlRunner() = default;

bool OffscreenGlRunner::runInContext(const std::function<void()>& work) {
    if (!m_tried) {
        m_tried = true;
        try {
            m_gl = std::make_unique<OffscreenGl>();
        } catch (const GlError& e) {
            m_error = QString::fromUtf8(e.what());
        }
    }
    if (!m_gl)
        return false;
    m_gl->makeCurrent();
    work();
    m_gl->context()->doneCurrent();
    return true;
}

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
    if (m_pass)
        m_pass->abortQueuedUploads(); // a build waiting for the upload must not wait for us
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
    if (!m_pass) {
        m_pass = std::make_unique<ContextPass>(m_volume);
        // Slabs cross by a queued call by name; stop() aborts the queue and
        // waits for the build, so `this` outlives every call.
        m_pass->setUploadWaker([this] { QMetaObject::invokeMethod(this, "uploadSlabs", Qt::QueuedConnection); },
                               QueuedSlabBytes);
    }
    m_pass->resetQueuedUploads(); // stop() waited for the last build: none pushes now
    m_built = false;
    m_budget = budgetBytes;
    m_building = true;
    m_cancel = std::make_shared<std::atomic<bool>>(false);
    ContextPass* pass = m_pass.get();
    const int maxTexture = m_limits.maxTexture3D;
    auto cancel = m_cancel;
    // Progress crosses as an atomic and a queued call by name (no functor
    // copied between threads); stop() waits for the build, so `this`
    // outlives every call.
    auto reportProgress = [this](double done) {
        m_progress.store(done);
        QMetaObject::invokeMethod(this, "publishProgress", Qt::QueuedConnection);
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

void ContextPassDriver::publishProgress() { emit progress(m_progress.load()); }

void ContextPassDriver::uploadSlabs() {
    if (!m_pass || !m_gl || !m_building)
        return;
    QString error;
    m_gl->runInContext([&] {
        try {
            m_pass->uploadPending();
        } catch (const std::exception& e) {
            error = QString::fromUtf8(e.what());
        }
    });
    if (!error.isEmpty()) {
        // The build goes on; the pass uploads it again at its first frame and
        // reports there what still fails.
        m_pass->abortQueuedUploads();
    }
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
    const int bands =
        wait || m_bandTargetMs <= 0 ? 1 : std::clamp(int(std::ceil(m_lastPassMs / m_bandTargetMs)), 1, MaxBands);
    // Whole tiles of rows: llvmpipe bins in 64x64 tiles, and a band border
    // through a tile row would have that row rasterized twice.
    const int rows = (scene.viewportHeight + bands - 1) / bands;
    m_bands = {sceneCamera(scene, volume), scene.viewportWidth, scene.viewportHeight,
               (rows + BandRowMultiple - 1) / BandRowMultiple * BandRowMultiple, 0, settings, {}};
    m_bands.clock.start();
    QString error;
    const bool ran = m_gl && m_built && m_gl->runInContext([&] {
        try {
            m_pass->setTransferFunction(scene.tf);
            issueBand();
            if (m_bands.rows < m_bands.height)
                issueBand();
        } catch (const std::exception& e) {
            error = QString::fromUtf8(e.what());
        }
    });
    if (!ran && error.isEmpty()) {
        const QString why = m_gl ? m_gl->unavailableReason() : QString();
        error = why.isEmpty() ? tr("no OpenGL context for the GPU pass")
                              : tr("no OpenGL context for the GPU pass: %1").arg(why);
    }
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

// In the GL context; the next band of m_bands.
void ContextPassDriver::issueBand() {
    const Bands& b = m_bands;
    const PixelRect rows{0, b.next * b.rows, b.width, std::min(b.rows, b.height - b.next * b.rows)};
    m_pass->issue(b.camera, b.width, b.height, b.settings,
                  rows.height == b.height ? std::nullopt : std::optional(rows));
    ++m_bands.next;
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
            // Two bands in flight: the GPU never waits for this poll.
            while (m_bands.next * m_bands.rows < m_bands.height && m_pass->issuesInFlight() < 2) {
                issueBand();
                done = false;
            }
            if (done) {
                image = m_pass->readFrame();
                ms = double(m_bands.clock.nsecsElapsed()) / 1e6;
                m_lastPassMs = ms;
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
