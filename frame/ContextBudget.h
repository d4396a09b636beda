#pragma once

#include "GlContext.h"
#include "Scene.h"

#include <cstdint>
#include <optional>

namespace fovea {

// The context volume's budget for a scene: an explicit override (command
// line), else the scene's vram_budget_mib, else the driver's figure, else
// the "gpu/vramBudgetMiB" setting (1024 MiB unless the user changed it).
int64_t sceneBudgetBytes(const Scene& scene, const GlLimits& limits,
                         std::optional<double> overrideMiB = std::nullopt);

} // namespace fovea
