#include "MemoryBudget.h"

#include "Scene.h"
#include "Volume.h"

#include <QDir>
#include <QSettings>
#include <QStandardPaths>
#include <algorithm>
#include <cmath>

namespace fovea {

long long applyMemoryBudget(std::optional<double> sceneMiB) {
    int64_t bytes = defaultMemoryBudgetBytes();
    // The setting is held to the scene key's range; anything else is ignored.
    const double settingMiB = QSettings().value(QStringLiteral("memory/budgetMiB"), 0.0).toDouble();
    const bool settingValid =
        settingMiB >= SceneLimits::MinMemoryBudgetMiB && settingMiB <= SceneLimits::MaxMemoryBudgetMiB;
    if (sceneMiB || settingValid)
        bytes = std::max<int64_t>(int64_t(std::llround((sceneMiB ? *sceneMiB : settingMiB) * double(1 << 20))), 1);
    const QDir cache(QStandardPaths::writableLocation(QStandardPaths::CacheLocation));
    const QString scratch = cache.filePath(QStringLiteral("voxels"));
    const QString volumes = cache.filePath(QStringLiteral("volumes"));
    QDir().mkpath(scratch);
    QDir().mkpath(volumes);
    setVoxelStoragePolicy({bytes, QDir::toNativeSeparators(scratch).toStdString(),
                           QDir::toNativeSeparators(volumes).toStdString()});
    return bytes;
}

} // namespace fovea
