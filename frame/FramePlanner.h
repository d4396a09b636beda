#pragma once

#include "FullResolutionCache.h"
#include "GlContext.h"
#include "Scene.h"

#include <QImage>

#include <atomic>

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace fovea {

// What a frame's pixels depend on, as value types with a defaulted ==
// (docs/DESIGN.md, "The frame planner"). FrameKeys::of takes a Scene apart
// with a structured binding that names every field, so a field added to
// Scene does not compile until it is given a key.
struct ContextKey { // the context image: the GPU pass over the whole view
    QString volume, series;
    int width = 0, height = 0;
    std::optional<Camera> camera;
    TransferFunction tf;
    Shading shading;
    Classification classification = Classification::Post;
    Blend blend = Blend::Composite;
    Cuts cuts;
    bool rayJitter = false; // both passes' samples move
    RenderMode mode = RenderMode::Hybrid;
    std::optional<double> sampleDistance;
    double opacityUnitDistance = 1;
    std::optional<double> vramBudgetMiB;
    Rgb background;
    friend bool operator==(const ContextKey&, const ContextKey&) = default;
};
struct SamplingKey { // the CPU pass's extra rays and steps
    int raysPerPixel = 1, stepFactor = 1;
    friend bool operator==(const SamplingKey&, const SamplingKey&) = default;
};
struct LensKey {
    std::optional<TransferFunction> lensTf;
    std::optional<Shading> lensShading;
    std::optional<Blend> lensBlend;
    friend bool operator==(const LensKey&, const LensKey&) = default;
};
struct FrameKeys {
    ContextKey context;
    SamplingKey sampling;
    LensKey lens;
    std::optional<PixelRect> roi; // moves only choose which pixels the CPU renders
    static FrameKeys of(const Scene& scene);
    friend bool operator==(const FrameKeys&, const FrameKeys&) = default;
};

// What the scene shown before leaves stale for the next one. A stale
// context clears both caches; new sampling clears both caches (their pixels
// were cast with the old rays); a new lens TF clears the lens cache.
struct Staleness {
    bool context = false, cache = false, lens = false, roi = false;
    static Staleness between(const std::optional<FrameKeys>& shown, const FrameKeys& next);
    bool pixels() const { return context || cache || lens; } // the CPU work in flight is wasted
};

// One piece of CPU work: rectangles of the view, cast with these settings
// and the primary or the lens TF.
struct CpuWork {
    enum class Kind { Roi, Coarse, Refinement };
    std::vector<PixelRect> rects;
    RayCastSettings settings;
    bool lens = false;
    Kind kind = Kind::Roi;
    int64_t pixels() const;
};

struct PlanOptions {
    bool interacting = false;        // CPU-only drags take a coarser step
    bool keepFullResolution = true;  // off: only the current ROI's pixels are kept
    double lastFullCpuMs = 0;        // what the last full CPU-only frame took
    std::optional<double> vramBudgetOverrideMiB; // the command line's --vram-budget
};

struct FramePlan {
    Staleness stale;
    bool contextPass = false; // the GPU renders the context for this frame
    RayCastSettings contextSettings;
    int64_t contextBudgetBytes = 0;
    CpuWork cpu;
    double roiFraction = 0;   // ROI area / view area (1 in CPU-only mode)
    // CPU-only frames show when the CPU is done: an empty frame in between
    // would flicker. The other modes show the context as soon as it is there.
    bool waitForCpu = false;
};

// The frame planner: widget-free, used by RenderController (GUI) and
// `fovea render` (CLI) alike, on one thread. It keeps the scene shown, the
// full-resolution and lens caches and the context image; per request it
// says what is stale, what the CPU and GPU must render, and composes.
class FramePlanner {
  public:
    explicit FramePlanner(std::shared_ptr<const Volume> volume, GlLimits limits = {});

    const Volume& volume() const { return *m_volume; }

    // Compares `scene` with the scene shown, drops what it makes stale, and
    // makes it the scene shown.
    FramePlan plan(const Scene& scene, const PlanOptions& options = {});
    // Everything stale: the next plan renders the whole frame again.
    void forgetShown();
    const std::optional<Scene>& shown() const { return m_shown; }
    // Whether work planned for `scene` still belongs to the scene shown.
    bool isCurrent(const Scene& scene) const;

    // The next refinement tile: the missing full-resolution pixels of the
    // TileSize tile nearest the ROI (the view's centre without one), cast
    // with the scene's own settings so that a complete view is the CPU-only
    // frame. None outside hybrid mode or once every pixel is held.
    std::optional<CpuWork> nextRefinement() const;
    static constexpr int TileSize = 64;

    // The GPU's picture of the whole view for the scene shown.
    void setContextImage(const QImage& image);
    const QImage& contextImage() const { return m_context; }
    // Keeps the pixels of finished work (RGBA8, view-sized, `strideBytes`).
    void store(const CpuWork& work, const uint8_t* rgba, int64_t strideBytes);
    // Context image (or background) under the held full-resolution pixels
    // (and the lens pixels inside the ROI): the frame of the scene shown.
    QImage compose() const;

    const FullResolutionCache& cache() const { return m_cache; }
    // The whole view is held at full resolution.
    bool complete() const;

  private:
    RayCastSettings cpuSettings(const Scene& scene, const PlanOptions& options) const;
    bool lensActive(const Scene& scene) const;

    std::shared_ptr<const Volume> m_volume;
    GlLimits m_limits;
    std::optional<Scene> m_shown;
    std::optional<FrameKeys> m_shownKeys;
    FullResolutionCache m_cache, m_lensCache;
    QImage m_context;
    QImage m_coarse; // CPU-only: the last drag frame, never cached
};

class TransferFunctionCache;

// Casts `work` for `scene` into a view-sized RGBA8 buffer (rows of
// viewportWidth * 4 bytes), as the workstation's pool job and `fovea
// render` both do; stops between rows once `cancel` is set (stats.cancelled).
RayCastStats castCpuWork(TransferFunctionCache& tables, const Scene& scene, const CpuWork& work, uint8_t* rgba,
                         const std::atomic<bool>* cancel = nullptr);

// The scene's sample distance for the context pass: one ray per pixel and
// no step factor (oversampling is the CPU pass's, inside the ROI).
RayCastSettings contextSettings(const Scene& scene, const Volume& volume);

} // namespace fovea
