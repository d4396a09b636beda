#include "ContextBudget.h"

#include "ContextPass.h"

#include <QSettings>

namespace fovea {
namespace {

int64_t mibToBytes(double mib) { return int64_t(mib * double(1 << 20)); }

} // namespace

int64_t sceneBudgetBytes(const Scene& scene, const GlLimits& limits, std::optional<double> overrideMiB) {
    const std::optional<double> chosen = overrideMiB ? overrideMiB : scene.vramBudgetMiB;
    const double fallback = QSettings().value("gpu/vramBudgetMiB", 1024.0).toDouble();
    return contextBudgetBytes(chosen ? std::optional<int64_t>(mibToBytes(*chosen)) : std::nullopt, limits,
                              mibToBytes(fallback > 0 ? fallback : 1024.0));
}

} // namespace fovea
