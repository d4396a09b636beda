#pragma once

#include "Camera.h"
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
// budget, kept in RAM so a lost GL context can be rebuilt, uploaded to the
// GL context current at render time, and ray-cast over the whole view with
// the CPU pass's optical model.
class ContextPass {
  public:
    explicit ContextPass(std::shared_ptr<const Volume> volume);
    ~ContextPass();
    ContextPass(const ContextPass&) = delete;
    ContextPass& operator=(const ContextPass&) = delete;

    // CPU work, safe off the GL thread: downsamples to fit `budgetBytes`
    // (texture and distance map together) and the 3-D texture limit.
    // Returns false when cancelled.
    bool build(int64_t budgetBytes, int maxTexture3D, const std::atomic<bool>* cancel = nullptr,
               const std::function<void(double)>& progress = {});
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
    const Volume& contextVolume() const { return *m_context; }
    QStringList warnings() const { return m_warnings; }
    int uploads() const { return m_uploads; } // volume uploads so far (tests: rebuilds after loss)

  private:
    void attach(QOpenGLContext* context);
    void uploadVolumeWithRetry();

    std::shared_ptr<const Volume> m_volume;
    std::shared_ptr<const Volume> m_context;
    std::unique_ptr<MinMaxBlocks> m_blocks;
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
    int m_uploads = 0;
};

} // namespace fovea
