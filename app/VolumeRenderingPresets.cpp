#include "VolumeRenderingPresets.h"

#include "AtomicFile.h"
#include "PresetFile.h"
#include "RegularFile.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonDocument>
#include <QJsonObject>
#include <QStandardPaths>

namespace fovea {

namespace {

std::optional<VolumeRenderingPreset> parsePreset(const QJsonObject& o, QString* error) {
    if (!o["name"].isString() || o["name"].toString().trimmed().isEmpty()) {
        *error = QStringLiteral("a preset needs a \"name\"");
        return std::nullopt;
    }
    const auto blend =
        blendFromName(o["blend"].toString(QStringLiteral("composite")).toStdString());
    if (!blend)
        *error = QStringLiteral("\"blend\" must be composite, mip, minip or average");
    else if (o.contains("shading") && !o["shading"].isBool())
        *error = QStringLiteral("\"shading\" must be true or false");
    else if (o.contains("modality") && !o["modality"].isString())
        *error = QStringLiteral("\"modality\" must be a string");
    if (!error->isEmpty())
        return std::nullopt;
    QJsonObject points;
    for (const char* key : {"opacity", "color", "window"})
        if (o.contains(key))
            points[key] = o[key];
    const auto tf = TransferFunction::fromJson(points, error);
    if (!tf)
        return std::nullopt;
    const std::optional<bool> shaded =
        o.contains("shading") ? std::optional(o["shading"].toBool()) : std::nullopt;
    return VolumeRenderingPreset{o["name"].toString().trimmed(),
                                 o["modality"].toString(),
                                 *tf,
                                 o["default"].toBool(),
                                 *blend,
                                 shaded};
}

int indexIn(const QList<VolumeRenderingPreset>& list, const QString& name) {
    for (int i = 0; i < list.size(); ++i)
        if (list[i].name == name)
            return i;
    return -1;
}

QString describe(const QJsonObject& o, int index) {
    const QString name = o["name"].toString();
    return name.isEmpty() ? QStringLiteral("entry %1").arg(index + 1)
                          : QStringLiteral("'%1'").arg(name);
}

} // namespace

QList<VolumeRenderingPreset> parseVolumeRenderingPresets(const QJsonArray& list,
                                                         QStringList* skipped) {
    QList<VolumeRenderingPreset> presets;
    for (int i = 0; i < list.size(); ++i) {
        const QJsonObject o = list[i].toObject();
        QString error;
        if (!list[i].isObject())
            error = QStringLiteral("not an object");
        const auto preset = error.isEmpty() ? parsePreset(o, &error) : std::nullopt;
        if (preset)
            presets.append(*preset);
        else if (skipped)
            skipped->append(QStringLiteral("%1: %2").arg(describe(o, i), error));
    }
    return presets;
}

QJsonArray volumeRenderingPresetsToJson(const QList<VolumeRenderingPreset>& presets) {
    QJsonArray list;
    for (const VolumeRenderingPreset& p : presets) {
        QJsonObject o = p.tf.toJson().toObject();
        o["name"] = p.name;
        if (!p.modality.isEmpty())
            o["modality"] = p.modality;
        if (p.isDefault)
            o["default"] = true;
        if (p.blend != Blend::Composite)
            o["blend"] = QString::fromLatin1(blendName(p.blend));
        if (p.shaded)
            o["shading"] = *p.shaded;
        list.append(o);
    }
    return list;
}

QList<VolumeRenderingPreset> volumeRenderingPresets() {
    QStringList skipped;
    const QList<VolumeRenderingPreset> presets =
        parseVolumeRenderingPresets(readPresetFile("volume-rendering"), &skipped);
    for (const QString& why : skipped)
        qWarning("volume-rendering preset skipped: %s", qPrintable(why));
    return presets;
}

std::optional<QJsonArray> readPresetList(const QString& file, QString* error) {
    const RegularFile opened(QFile::encodeName(file).toStdString());
    if (!opened.ok()) {
        *error = QStringLiteral("%1 %2").arg(file, QString::fromStdString(opened.error()));
        return std::nullopt;
    }
    if (opened.size() > UserPresets::MaxFileBytes) {
        *error = QStringLiteral("%1 is %2 MiB; a preset list is at most %3 MiB")
                     .arg(file)
                     .arg(double(opened.size()) / (1 << 20), 0, 'f', 1)
                     .arg(UserPresets::MaxFileBytes >> 20);
        return std::nullopt;
    }
    QFile in;
    if (!in.open(opened.fd(), QIODevice::ReadOnly, QFileDevice::DontCloseHandle)) {
        *error = QStringLiteral("cannot read %1: %2").arg(file, in.errorString());
        return std::nullopt;
    }
    QJsonParseError parse{};
    const QJsonDocument doc = QJsonDocument::fromJson(in.read(UserPresets::MaxFileBytes), &parse);
    if (parse.error != QJsonParseError::NoError || !doc.isArray()) {
        *error = parse.error != QJsonParseError::NoError
                     ? QStringLiteral("%1 is not JSON (%2 at byte %3)")
                           .arg(file, parse.errorString())
                           .arg(parse.offset)
                     : QStringLiteral("%1 is not a preset list (a JSON array)").arg(file);
        return std::nullopt;
    }
    if (doc.array().size() > UserPresets::MaxPresets) {
        *error = QStringLiteral("%1 holds %2 presets; at most %3 are kept")
                     .arg(file)
                     .arg(doc.array().size())
                     .arg(UserPresets::MaxPresets);
        return std::nullopt;
    }
    return doc.array();
}

QString writePresetList(const QString& file, const QList<VolumeRenderingPreset>& presets) {
    if (!QDir().mkpath(QFileInfo(file).absolutePath()))
        return QStringLiteral("cannot make the folder %1").arg(QFileInfo(file).absolutePath());
    return writeFileAtomically(file, QJsonDocument(volumeRenderingPresetsToJson(presets)).toJson());
}

QString UserPresets::defaultFile() {
    return QDir(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation))
        .filePath(QStringLiteral("presets/volume-rendering.json"));
}

UserPresets::UserPresets(QString file) : m_file(std::move(file)) {}

QString UserPresets::load() {
    m_presets.clear();
    removeStalePartFiles(m_file); // a save killed mid-write: its part was never the list
    if (!QFileInfo::exists(m_file))
        return {};
    QString error;
    const auto list = readPresetList(m_file, &error);
    if (!list)
        return error;
    QStringList skipped;
    m_presets = parseVolumeRenderingPresets(*list, &skipped);
    for (VolumeRenderingPreset& p : m_presets)
        p.isDefault = false; // a user's preset is chosen, never opened with
    return skipped.isEmpty() ? QString()
                             : QStringLiteral("%1: skipped %2").arg(m_file, skipped.join("; "));
}

int UserPresets::indexOf(const QString& name) const {
    return indexIn(m_presets, name);
}

QString UserPresets::save(const VolumeRenderingPreset& preset) {
    VolumeRenderingPreset kept = preset;
    kept.name = kept.name.trimmed();
    kept.isDefault = false;
    if (kept.name.isEmpty())
        return QStringLiteral("a preset needs a name");
    QList<VolumeRenderingPreset> next = m_presets;
    if (const int at = indexOf(kept.name); at >= 0)
        next[at] = kept;
    else if (next.size() >= MaxPresets)
        return QStringLiteral("at most %1 presets are kept; delete one first").arg(MaxPresets);
    else
        next.append(kept);
    return commit(std::move(next));
}

QString UserPresets::rename(const QString& from, const QString& to) {
    const int at = indexOf(from);
    const QString name = to.trimmed();
    if (at < 0)
        return QStringLiteral("there is no preset '%1'").arg(from);
    if (name.isEmpty())
        return QStringLiteral("a preset needs a name");
    if (name != from && indexOf(name) >= 0)
        return QStringLiteral("a preset named '%1' exists already").arg(name);
    QList<VolumeRenderingPreset> next = m_presets;
    next[at].name = name;
    return commit(std::move(next));
}

QString UserPresets::remove(const QString& name) {
    const int at = indexOf(name);
    if (at < 0)
        return QStringLiteral("there is no preset '%1'").arg(name);
    QList<VolumeRenderingPreset> next = m_presets;
    next.removeAt(at);
    return commit(std::move(next));
}

QString UserPresets::importFrom(const QString& file, int* imported, QStringList* skipped) {
    *imported = 0;
    QString error;
    const auto list = readPresetList(file, &error);
    if (!list)
        return error;
    QList<VolumeRenderingPreset> next = m_presets;
    for (VolumeRenderingPreset p : parseVolumeRenderingPresets(*list, skipped)) {
        p.isDefault = false;
        if (const int at = indexIn(next, p.name); at >= 0)
            next[at] = p;
        else
            next.append(p);
        ++*imported;
    }
    if (next.size() > MaxPresets)
        return QStringLiteral("the import would make %1 presets; at most %2 are kept")
            .arg(next.size())
            .arg(MaxPresets);
    if (*imported == 0)
        return QStringLiteral("%1 holds no preset Fovea can read").arg(file);
    return commit(std::move(next));
}

QString UserPresets::exportTo(const QString& file) const {
    return writePresetList(file, m_presets);
}

QString UserPresets::commit(QList<VolumeRenderingPreset> next) {
    if (QString error = writePresetList(m_file, next); !error.isEmpty())
        return error;
    m_presets = std::move(next);
    return {};
}

} // namespace fovea
