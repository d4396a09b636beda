#include "MemoryBudget.h"

#include "Volume.h"

#include <QDir>
#include <QSettings>
#include <QStandardPaths>
#include <cmath>

namespace fovea {

long long applyMemoryBudget(std::optional<double> sceneMiB) {
    int64_t bytes = defaultMemoryBudgetBytes();
    const QVariant setting = QSettings().value(QStringLiteral("memory/budgetMiB"));
    const double settingMiB = setting.isValid() ? setting.toDouble() : 0.0;
    if (sceneMiB)
        bytes = int64_t(std::llround(*sceneMiB * double(1 << 20)));
    else if (settingMiB > 0 && std::isfinite(settingMiB))
        bytes =
            int64_t(std::llround(std::min(settingMiB, 1024.0 * 1024.0 * 1024.0) * double(1 << 20)));
    bytes = std::max<int64_t>(bytes, 1);
    const QString folder = QDir(QStandardPaths::writableLocation(QStandardPaths::CacheLocation))
                               .filePath(QStringLiteral("voxels"));
    QDir().mkpath(folder);
    setVoxelStoragePolicy({bytes, QDir::toNativeSeparators(folder).toStdString()});
    return bytes;
}

} // namespace fovea
