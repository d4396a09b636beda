#include "ContextPass.h"

#include "GlRayCaster.h"

#include <QOpenGLContext>

#include <algorithm>
#include <cmath>

namespace fovea {
namespace {

// Texture bytes per voxel byte: 2 per voxel plus the distance map's 8 per
// block of 4^3 cells.
constexpr double VoxelShareOfBudget = 2.0 / (2.0 + 8.0 / 64.0);
constexpr int MaxOutOfMemoryRetries = 8;

QString mib(int64_t bytes) { return QString::number(double(bytes) / double(1 << 20), 'f', 0) + " MiB"; }

} // namespace

int64_t contextBudgetBytes(std::optional<int64_t> overrideBytes, const GlLimits& limits,
                           int64_t fallbackBytes) {
    if (overrideBytes)
        return *overrideBytes;
    if (limits.driverFreeBytes > 0)
        return limits.driverFreeBytes / 4 * 3;
    return fallbackBytes;
}

ContextPass::ContextPass(std::shared_ptr<const Volume> volume) : m_volume(std::move(volume)) {}

ContextPass::~ContextPass() {
    QObject::disconnect(m_lostConnection);
    if (m_gl && QOpenGLContext::currentContext() != m_glContext)
        m_gl->abandon(); // not current: its objects go with their context
}

bool ContextPass::build(int64_t budgetBytes, int maxTexture3D, const std::atomic<bool>* cancel,
                        const std::function<void(double)>& progress) {
    m_budget = budgetBytes;
    m_maxTexture3D = maxTexture3D;
    const ContextScale scale =
        contextScale(*m_volume, int64_t(double(budgetBytes) * VoxelShareOfBudget), maxTexture3D);
    std::shared_ptr<const Volume> context;
    if (scale.factor >= 1.0)
        context = m_volume; // the volume itself fits: no copy
    else
        context = std::make_shared<const Volume>(makeContextVolume(*m_volume, scale, cancel, progress));
    if (context->isEmpty())
        return false;
    m_scale = scale;
    m_context = std::move(context);
    m_blocks = std::make_unique<MinMaxBlocks>(*m_context);
    m_prepared.reset();
    if (m_tf)
        setTransferFunction(*m_tf);
    m_volumeUploaded = m_tfUploaded = false;
    return true;
}

void ContextPass::setTransferFunction(const TransferFunction& tf) {
    if (m_tf == tf && m_prepared)
        return; // a camera move keeps the table and the empty-space map
    m_tf = tf;
    if (!m_blocks)
        return;
    m_prepared = std::make_unique<PreparedTransferFunction>(tf, *m_context, *m_blocks);
    m_tfUploaded = false;
}

void ContextPass::contextLost() {
    QObject::disconnect(m_lostConnection);
    if (m_gl)
        m_gl->abandon();
    m_gl.reset();
    m_glContext = nullptr;
    m_volumeUploaded = m_tfUploaded = false;
}

void ContextPass::attach(QOpenGLContext* context) {
    if (context == m_glContext && m_gl)
        return;
    contextLost();
    m_gl = std::make_unique<GlRayCaster>();
    m_glContext = context;
    m_lostConnection = QObject::connect(context, &QOpenGLContext::aboutToBeDestroyed,
                                        [this] { contextLost(); });
}

void ContextPass::uploadVolumeWithRetry() {
    for (int attempt = 0;; ++attempt) {
        try {
            m_gl->uploadVolume(*m_context);
            ++m_uploads;
            m_volumeUploaded = true;
            return;
        } catch (const GlOutOfMemory& e) {
            if (attempt >= MaxOutOfMemoryRetries)
                throw;
            const double previous = m_scale.factor;
            // Half of what failed (the budget itself may be far larger).
            const int64_t held = int64_t(double(m_scale.bytes) / VoxelShareOfBudget);
            const int64_t smaller = std::min(m_budget, held) / 2;
            build(smaller, m_maxTexture3D); // throws InputError below the smallest grid
            m_warnings.append(QStringLiteral("%1; the context volume was rebuilt for %2 (scale %3 instead of %4)")
                                  .arg(QString::fromStdString(e.what()), mib(smaller))
                                  .arg(m_scale.factor, 0, 'g', 4)
                                  .arg(previous, 0, 'g', 4));
        }
    }
}

void ContextPass::upload(const RayCastSettings& settings) {
    QOpenGLContext* context = QOpenGLContext::currentContext();
    if (!context)
        throw GlError("no current OpenGL context for the context pass");
    if (!m_context || !m_prepared)
        throw GlError("the context pass has no volume or transfer function yet");
    attach(context);
    if (!m_volumeUploaded)
        uploadVolumeWithRetry();
    const double ratio = settings.sampleDistance / std::max(settings.stepFactor, 1) / settings.opacityUnitDistance;
    if (!m_tfUploaded || ratio != m_uploadedRatio || settings.classification != m_uploadedClassification) {
        m_gl->uploadClassification(*m_prepared, ratio, settings.classification);
        m_uploadedRatio = ratio;
        m_uploadedClassification = settings.classification;
        m_tfUploaded = true;
    }
}

double ContextPass::render(const Camera& camera, int width, int height, const RayCastSettings& settings) {
    upload(settings);
    return m_gl->render(camera, width, height, settings);
}

void ContextPass::issue(const Camera& camera, int width, int height, const RayCastSettings& settings,
                        std::optional<PixelRect> rows) {
    upload(settings);
    m_gl->issue(camera, width, height, settings, rows);
}

bool ContextPass::finished(uint64_t timeoutNs) { return !m_gl || m_gl->finished(timeoutNs); }

int ContextPass::issuesInFlight() const { return m_gl ? m_gl->issuesInFlight() : 0; }

QImage ContextPass::readFrame() { return m_gl ? m_gl->readFrame() : QImage(); }

unsigned ContextPass::frameTexture() const { return m_gl ? m_gl->frameTexture() : 0; }

} // namespace fovea
