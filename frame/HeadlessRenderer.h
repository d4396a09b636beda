#pragma once

#include "ContextPass.h"
#include "FramePlanner.h"
#include "TransferFunctionCache.h"

#include <QImage>

#include <limits>
#include <memory>
#include <optional>

namespace fovea {

// What one headless frame cost, in milliseconds of wall time from its start;
// a part the mode does not have is NaN.
struct HeadlessTimes {
    static constexpr double None = std::numeric_limits<double>::quiet_NaN();
    double total = 0, context = None, roi = None, compose = 0;
    double overlap = None; // hybrid frames: the time both passes ran at once
    RayCastStats cpuStats;
};

// A frame of a scene rendered as the workstation renders it, without a
// window (`fovea render`, the benchmarks): the FramePlanner decides and
// composes, the CPU job starts first on the render pool, the GL pass runs
// behind a fence meanwhile. Scenes with a context pass need a current GL
// context (OffscreenGl) for the renderer's whole life.
class HeadlessRenderer {
  public:
    HeadlessRenderer(std::shared_ptr<const Volume> volume, const GlLimits& limits,
                     std::optional<double> vramBudgetOverrideMiB = std::nullopt);

    // The context volume for the scene's budget, its upload and the shader's
    // first draw, the CPU's tables: everything a first frame would also pay.
    // render() prepares a scene it was not prepared for.
    void prepare(const Scene& scene);
    // One whole frame from nothing cached. `concurrent` off: the GL pass is
    // waited for before the CPU job starts (the serial baseline).
    QImage render(const Scene& scene, bool concurrent = true, HeadlessTimes* times = nullptr);

    const ContextPass* contextPass() const { return m_pass ? &*m_pass : nullptr; }

  private:
    std::shared_ptr<const Volume> m_volume;
    GlLimits m_limits;
    PlanOptions m_options;
    FramePlanner m_planner;
    TransferFunctionCache m_tables;
    std::optional<ContextPass> m_pass;
    std::optional<int64_t> m_builtBudget;
    std::optional<Scene> m_preparedFor;
};

} // namespace fovea
