#pragma once

#include "Blend.h"
#include "TransferFunction.h"
#include "VolumeHistogram.h"

#include <QDockWidget>

#include <optional>

class QComboBox;

namespace fovea {

class TransferFunctionEditor;

struct VolumeRenderingPreset {
    QString name;
    QString modality; // "CT", "MR"
    TransferFunction tf;
    bool isDefault = false; // what a study of its modality opens with
    Blend blend = Blend::Composite; // a preset carries its mode ("blend": "mip" is an angio MIP)
    std::optional<bool> shaded;     // "shading": whether it lights the volume; absent: the user's setting stays
};

// The volume-rendering presets, read from
// resources/presets/volume-rendering.json (numbers from 3D Slicer's
// presets.xml); an entry that does not parse is skipped with a warning.
QList<VolumeRenderingPreset> volumeRenderingPresets();

// The primary transfer function (DESIGN.md, "Transfer-function editor"): a
// preset box and the point editor over the volume's histogram. The
// Window/Level dock stays the quick ramp: its window shows here as the
// ramp's points. Setters never emit.
class TransferFunctionDock : public QDockWidget {
    Q_OBJECT
  public:
    explicit TransferFunctionDock(QWidget* parent = nullptr);

    void setTransferFunction(const TransferFunction& tf);
    TransferFunction transferFunction() const;
    void setHistogram(VolumeHistogram histogram);
    const QList<VolumeRenderingPreset>& presets() const { return m_presets; }
    // The preset a study of `modality` opens with; none for other modalities.
    std::optional<TransferFunction> defaultFor(const QString& modality) const;
    // Whether that preset lights the volume (none: it leaves the setting).
    std::optional<bool> defaultShadingFor(const QString& modality) const;

  signals:
    // The user edited the points or chose a preset.
    void transferFunctionChanged(const fovea::TransferFunction& tf);
    void presetChosen(const fovea::TransferFunction& tf);
    // The blend mode of the preset chosen (after presetChosen).
    void presetBlendChosen(fovea::Blend blend);
    // The preset chosen lights the volume or not (after presetBlendChosen; only for a preset that says).
    void presetShadingChosen(bool shaded);

  private:
    void showMatchingPreset();

    QComboBox* m_presetBox;
    TransferFunctionEditor* m_editor;
    QList<VolumeRenderingPreset> m_presets;
};

} // namespace fovea
