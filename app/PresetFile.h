#pragma once

#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>

namespace fovea {

// The JSON array of a preset file in the program's resources
// (resources/presets/NAME.json); empty, with a warning, when it cannot be read.
inline QJsonArray readPresetFile(const char* name) {
    QFile file(QStringLiteral(":/fovea/presets/%1.json").arg(QLatin1String(name)));
    if (!file.open(QIODevice::ReadOnly)) {
        qWarning("presets: cannot read %s", qPrintable(file.fileName()));
        return {};
    }
    return QJsonDocument::fromJson(file.readAll()).array();
}

} // namespace fovea
