#include "ContextPass.h"

#include "ContextFilter.h"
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
    chooseScale(budgetBytes);
    QOpenGLContext* current = QOpenGLContext::currentContext();
    if (current)
        attach(current);
    if (m_scale.factor >= 1.0) { // the volume itself fits: no copy, uploaded as it is
        m_blocks = std::make_unique<MinMaxBlocks>(*m_volume);
    } else if (current) {
        bool streamed = false;
        retryingOutOfMemory([&] { streamed = stream(cancel, progress, true); }); // a smaller scale stays < 1
        if (!streamed)
            return false;
    } else if (!stream(cancel, progress, false)) {
        return false;
    }
    m_prepared.reset();
    if (m_tf)
        setTransferFunction(*m_tf);
    m_tfUploaded = false;
    return true;
}

void ContextPass::chooseScale(int64_t budgetBytes) {
    m_scale = contextScale(*m_volume, int64_t(double(budgetBytes) * VoxelShareOfBudget), m_maxTexture3D);
    m_geometry = m_volume->geometry();
    m_geometry.dims = m_scale.dims;
    m_geometry.spacing = m_scale.spacing;
    m_blocks.reset();
    m_volumeUploaded = false;
}

// Streams the context volume from the volume into the current context's
// texture or the queue, with its min/max blocks the first time.
bool ContextPass::stream(const std::atomic<bool>* cancel, const std::function<void(double)>& progress,
                         bool toTexture) {
    std::optional<MinMaxBlocks> blocks;
    if (!m_blocks) {
        MemoryPlan("the context volume's min/max blocks")
            .add(MinMaxBlocks::blockCountFor(m_scale.dims), MinMaxBlocks::BytesPerBlock, "blocks")
            .check();
        blocks.emplace(m_scale.dims);
    }
    if (toTexture) {
        m_gl->beginVolume(m_geometry);
        m_textureBegun = true;
        m_slicesUploaded = 0;
    }
    const int64_t slice = m_scale.dims.x * m_scale.dims.y;
    const bool streamed = streamContextVolume(
        *m_volume, m_scale,
        [&](int64_t z0, int64_t depth, const int16_t* voxels) {
            if (blocks)
                blocks->addSlices(z0, depth, voxels);
            if (toTexture) {
                m_gl->uploadSlices(z0, depth, voxels);
                m_slicesUploaded += depth;
            } else {
                m_slabs.push(z0, depth, voxels, depth * slice);
            }
        },
        cancel, progress);
    if (!streamed)
        return false;
    if (blocks) {
        blocks->finish();
        m_blocks = std::make_unique<MinMaxBlocks>(std::move(*blocks));
    }
    if (toTexture) {
        m_gl->endVolume();
        ++m_uploads;
        m_volumeUploaded = true;
    }
    return true;
}

void ContextPass::setUploadWaker(std::function<void()> wake, int64_t capBytes) {
    m_slabs.setWaker(std::move(wake), capBytes);
}

void ContextPass::abortQueuedUploads() { m_slabs.abort(); }

void ContextPass::resetQueuedUploads() { m_slabs.reset(); }

void ContextPass::uploadPending() {
    std::vector<ContextSlabQueue::Slab> slabs = m_slabs.takeAll();
    if (slabs.empty() || m_volumeUploaded)
        return;
    QOpenGLContext* context = QOpenGLContext::currentContext();
    if (!context)
        throw GlError("no current OpenGL context for the context pass");
    attach(context);
    try {
        if (!m_textureBegun) {
            m_gl->beginVolume(m_geometry);
            m_textureBegun = true;
            m_slicesUploaded = 0;
        }
        for (const ContextSlabQueue::Slab& slab : slabs) {
            m_gl->uploadSlices(slab.z0, slab.depth, slab.voxels.data());
            m_slicesUploaded += slab.depth;
        }
        if (m_slicesUploaded == m_scale.dims.z) {
            m_gl->endVolume();
            ++m_uploads;
            m_volumeUploaded = true;
        }
    } catch (const GlOutOfMemory&) {
        // The slices so far are lost with the texture, so it cannot complete:
        // upload() streams again and takes the smaller budget from there.
        m_textureBegun = false;
    }
}

void ContextPass::setTransferFunction(const TransferFunction& tf) {
    if (m_tf == tf && m_prepared)
        return; // a camera move keeps the table and the empty-space map
    m_tf = tf;
    if (!m_blocks)
        return;
    m_prepared = std::make_unique<PreparedTransferFunction>(tf, m_geometry.valueMap, *m_blocks);
    m_tfUploaded = false;
}

void ContextPass::contextLost() {
    QObject::disconnect(m_lostConnection);
    if (m_gl)
        m_gl->abandon();
    m_gl.reset();
    m_glContext = nullptr;
    m_volumeUploaded = m_tfUploaded = m_textureBegun = false;
    m_slicesUploaded = 0;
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

void ContextPass::retryingOutOfMemory(const std::function<void()>& work) {
    for (int attempt = 0;; ++attempt) {
        try {
            work();
            return;
        } catch (const GlOutOfMemory& e) {
            if (attempt >= MaxOutOfMemoryRetries)
                throw;
            const double previous = m_scale.factor;
            // Half of what failed (the budget itself may be far larger).
            const int64_t held = int64_t(double(m_scale.bytes) / VoxelShareOfBudget);
            const int64_t smaller = std::min(m_budget, held) / 2;
            m_budget = smaller;
            chooseScale(smaller); // throws InputError below the smallest grid
            m_prepared.reset();
            m_tfUploaded = false;
            m_warnings.append(QStringLiteral("%1; the context volume was rebuilt for %2 (scale %3 instead of %4)")
                                  .arg(QString::fromStdString(e.what()), mib(smaller))
                                  .arg(m_scale.factor, 0, 'g', 4)
                                  .arg(previous, 0, 'g', 4));
        }
    }
}

void ContextPass::uploadVolume() {
    if (m_scale.factor >= 1.0) {
        if (!m_blocks)
            m_blocks = std::make_unique<MinMaxBlocks>(*m_volume);
        m_gl->uploadVolume(*m_volume);
        ++m_uploads;
        m_volumeUploaded = true;
    } else {
        stream(nullptr, {}, true);
    }
}

void ContextPass::upload(const RayCastSettings& settings) {
    QOpenGLContext* context = QOpenGLContext::currentContext();
    if (!context)
        throw GlError("no current OpenGL context for the context pass");
    if (m_scale.dims.x == 0 || !m_tf)
        throw GlError("the context pass has no volume or transfer function yet");
    attach(context);
    const double ratio = settings.sampleDistance / std::max(settings.stepFactor, 1) / settings.opacityUnitDistance;
    retryingOutOfMemory([&] {
        if (!m_volumeUploaded)
            uploadPending(); // what a build off this thread queued
        if (!m_volumeUploaded)
            uploadVolume(); // s = 1, a lost context, or a smaller scale after an out-of-memory
        if (!m_prepared)
            setTransferFunction(*m_tf);
        if (!m_tfUploaded || ratio != m_uploadedRatio || settings.classification != m_uploadedClassification ||
            settings.blend != m_uploadedBlend) {
            m_gl->uploadClassification(*m_prepared, ratio, settings.classification, settings.blend);
            m_uploadedRatio = ratio;
            m_uploadedClassification = settings.classification;
            m_uploadedBlend = settings.blend;
            m_tfUploaded = true;
        }
    });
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
