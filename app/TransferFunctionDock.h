#pragma once

#include "Blend.h"
#include "TransferFunction.h"
#include "VolumeHistogram.h"
#include "VolumeRenderingPresets.h"

#include <QDockWidget>

#include <optional>

class QComboBox;
class QMenu;
class QToolButton;

namespace fovea {

class TransferFunctionEditor;

// The primary transfer function (DESIGN.md, "Transfer-function editor"): a
// preset box and the point editor over the volume's histogram. The
// Window/Level dock stays the quick ramp: its window shows here as the
// ramp's points. The user's own presets follow the built-in ones in the box
// (saved, renamed, deleted, imported and exported from its menu, kept in
// the data folder: UserPresets). Setters never emit.
class TransferFunctionDock : public QDockWidget {
    Q_OBJECT
  public:
    explicit TransferFunctionDock(QWidget* parent = nullptr);

    void setTransferFunction(const TransferFunction& tf);
    TransferFunction transferFunction() const;
    void setHistogram(VolumeHistogram histogram);
    // The built-in presets, then the user's.
    const QList<VolumeRenderingPreset>& presets() const { return m_presets; }
    const UserPresets& userPresets() const { return m_user; }
    // What a preset saved now carries besides the TF: the study's modality
    // and the scene's blend and shading.
    void setLook(const QString& modality, Blend blend, bool shaded);

    // The preset menu's actions without their dialogs (for automation); an
    // error in plain words, empty on success, and also shown by message().
    QString saveUserPreset(const QString& name);
    QString renameUserPreset(const QString& from, const QString& to);
    QString deleteUserPreset(const QString& name);
    QString importPresets(const QString& file);
    QString exportPresets(const QString& file);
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

    // A line for the status bar: what a preset action did or why it failed.
    void message(const QString& text);

  private:
    QToolButton* makePresetMenu(QWidget* parent);
    void choosePreset(int index);
    void listPresets();
    void showMatchingPreset();
    // The user preset the box shows, or null.
    const VolumeRenderingPreset* chosenUserPreset() const;
    QString report(const QString& error, const QString& done);

    QComboBox* m_presetBox;
    TransferFunctionEditor* m_editor;
    QList<VolumeRenderingPreset> m_builtIn;
    UserPresets m_user;
    QList<VolumeRenderingPreset> m_presets; // m_builtIn then m_user's
    QString m_modality;
    Blend m_blend = Blend::Composite;
    bool m_shaded = false;
    QAction* m_renameAction = nullptr;
    QAction* m_deleteAction = nullptr;
};

} // namespace fovea
