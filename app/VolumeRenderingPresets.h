#pragma once

#include "Blend.h"
#include "TransferFunction.h"

#include <QJsonArray>
#include <QList>
#include <QString>
#include <QStringList>
#include <optional>

namespace fovea {

struct VolumeRenderingPreset {
    QString name;
    QString modality; // "CT", "MR"; empty: any
    TransferFunction tf;
    bool isDefault = false;         // what a study of its modality opens with
    Blend blend = Blend::Composite; // a preset carries its mode ("blend": "mip" is an angio MIP)
    std::optional<bool>
        shaded; // "shading": whether it lights the volume; absent: the user's setting stays
};

// A preset list in the JSON form of resources/presets/volume-rendering.json:
// [{name, modality, default, blend, shading, opacity, color | window}, ...].
// An entry that does not parse is left out and described in *skipped.
QList<VolumeRenderingPreset> parseVolumeRenderingPresets(const QJsonArray& list,
                                                         QStringList* skipped);
QJsonArray volumeRenderingPresetsToJson(const QList<VolumeRenderingPreset>& presets);

// The built-in presets (numbers from 3D Slicer's presets.xml); an entry that
// does not parse is skipped with a warning.
QList<VolumeRenderingPreset> volumeRenderingPresets();

// The user's own presets, one JSON list in the data folder in the built-in
// file's form. Every change is written to a temporary file and renamed over
// the list (writeFileAtomically), so a failed write leaves the previous list intact
// and the change is undone in memory too. Methods return an error in plain
// words, empty on success.
class UserPresets {
  public:
    static constexpr qint64 MaxFileBytes = 4 << 20; // a list is a few kB; a bigger file is not one
    static constexpr int MaxPresets = 1000;

    // <data folder>/presets/volume-rendering.json
    static QString defaultFile();
    explicit UserPresets(QString file = defaultFile());

    // Reads the file (a missing file is an empty list).
    QString load();
    const QList<VolumeRenderingPreset>& presets() const { return m_presets; }
    int indexOf(const QString& name) const;

    // A preset of the same name is replaced.
    QString save(const VolumeRenderingPreset& preset);
    QString rename(const QString& from, const QString& to);
    QString remove(const QString& name);
    // Adds the file's presets (same names replaced); *imported counts them,
    // *skipped describes the entries left out.
    QString importFrom(const QString& file, int* imported, QStringList* skipped);
    QString exportTo(const QString& file) const;

  private:
    QString commit(QList<VolumeRenderingPreset> next);

    QString m_file;
    QList<VolumeRenderingPreset> m_presets;
};

// Reads a preset list file with UserPresets' limits.
std::optional<QJsonArray> readPresetList(const QString& file, QString* error);
// Writes a preset list atomically.
QString writePresetList(const QString& file, const QList<VolumeRenderingPreset>& presets);

} // namespace fovea
