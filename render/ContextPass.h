#pragma once

#include "Camera.h"
#include "ContextSlabQueue.h"
#include "ContextVolume.h"
#include "CpuRayCaster.h"
#include "GlContext.h"
#include "MinMaxBlocks.h"
#include "TransferFunction.h"
#include "Volume.h"

#include <QImage>
#include <QMetaObject>
#include <QStringList>

#include <atomic>
#include <functional>
#include <memory>
#include <optional>

class QOpenGLContext;

namespace fovea {

class GlRayCaster;

// The budget for the context volume: the override when given, else three
// quarters of what the driver says is free (headroom for framebuffers and
// other programs), else the fallback (a setting; DESIGN.md's 1024 MiB).
int64_t contextBudgetBytes(std::optional<int64_t> overrideBytes, const GlLimits& limits,
                           int64_t fallbackBytes);

// The GPU pass of the hybrid frame: the context volume downsampled to the
// budget and ray-cast over the whole view with the CPU pass's optical model.
// The context volume has no CPU copy: it is streamed to the GPU slab by slab
// as it is built (the volume itself is uploaded where s = 1), and streamed
// again from the volume after a lost GL context (DESIGN.md, "Building the
// context volume").
class ContextPass {
  public:
    explicit ContextPass(std::shared_ptr<const Volume> volume);
    ~ContextPass();
    ContextPass(const ContextPass&) = delete;
    ContextPass& operator=(const ContextPass&) = delete;

    // Downsamples to fit `budgetBytes` (texture and distance map together)
    // and the 3-D texture limit, with the context's min/max blocks from the
    // same slabs. With a GL context current on the calling thread, each slab
    // goes straight into its texture; otherwise (a pool thread) the slabs
    // queue for uploadPending() on the GL thread. Returns false when
    // cancelled.
    bool build(int64_t budgetBytes, int maxTexture3D, const std::atomic<bool>* cancel = nullptr,
               const std::function<void(double)>& progress = {});
    // Bounds the queue of a build off the GL thread: `wake` (called on the
    // building thread) should have the GL thread call uploadPending().
    void setUploadWaker(std::function<void()> wake, int64_t capBytes);
    // GL work: uploads what a build has queued so far.
    void uploadPending();
    // Lets a build waiting on a full queue go on, dropping its slabs (its
    // consumer is about to wait for it).
    void abortQueuedUploads();
    // Empties the queue and lifts an abort, before the next build off the
    // GL thread starts (never while one runs: that one could then wait on a
    // full queue for a consumer that waits for it).
    void resetQueuedUploads();
    void setTransferFunction(const TransferFunction& tf);

    // GL work, in the current context. Uploads what the context lacks (all
    // of it after a context change or loss); on GL_OUT_OF_MEMORY rebuilds at
    // half the budget and retries, with a warning. Returns GPU ms.
    double render(const Camera& camera, int width, int height, const RayCastSettings& settings);
    // render() without the wait: issues the frame behind a fence.
    void issue(const Camera& camera, int width, int height, const RayCastSettings& settings,
               std::optional<PixelRect> rows = std::nullopt);
    // Whether every issue is complete (GlRayCaster::finished); true when
    // nothing is in flight.
    bool finished(uint64_t timeoutNs = 0);
    int issuesInFlight() const;
    QImage readFrame();
    unsigned frameTexture() const;
    // Drops the GL objects without touching GL (their context is gone).
    void contextLost();
    // Makes sure the current context holds the volume and the TF's table for
    // these settings' step (timed apart from frames as part of "prepare").
    void upload(const RayCastSettings& settings);

    const ContextScale& scale() const { return m_scale; }
    QStringList warnings() const { return m_warnings; }
    int uploads() const { return m_uploads; } // volume uploads so far (tests: rebuilds after loss)

  private:
    void chooseScale(int64_t budgetBytes);
    bool stream(const std::atomic<bool>* cancel, const std::function<void(double)>& progress, bool toTexture);
    void uploadVolume();
    // Runs `work`; on GlOutOfMemory picks the scale for half of what failed
    // (with a warning) and runs it again, a few times at most.
    void retryingOutOfMemory(const std::function<void()>& work);
    void attach(QOpenGLContext* context);

    std::shared_ptr<const Volume> m_volume;
    VolumeGeometry m_geometry; // of the context volume
    std::unique_ptr<MinMaxBlocks> m_blocks;
    ContextSlabQueue m_slabs;
    int64_t m_slicesUploaded = 0; // into the texture begun for this context (GL thread)
    bool m_textureBegun = false;
    std::optional<TransferFunction> m_tf;
    std::unique_ptr<PreparedTransferFunction> m_prepared;
    ContextScale m_scale;
    int64_t m_budget = 0;
    int m_maxTexture3D = 0;
    QStringList m_warnings;

    std::unique_ptr<GlRayCaster> m_gl;
    QOpenGLContext* m_glContext = nullptr;
    QMetaObject::Connection m_lostConnection;
    bool m_volumeUploaded = false, m_tfUploaded = false;
    double m_uploadedRatio = -1;
    Classification m_uploadedClassification = Classification::Post;
    Blend m_uploadedBlend = Blend::Composite;
    int m_uploads = 0;
};

} // namespace fovea
