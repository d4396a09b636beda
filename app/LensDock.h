#pragma once

#include "Blend.h"
#include "Shading.h"
#include "TransferFunction.h"

#include <QDockWidget>

#include <optional>

class QCheckBox;
class QComboBox;
class QLabel;
class QPushButton;
class QTabWidget;
class QTableWidget;

namespace fovea {

struct LensPreset {
    QString name;
    TransferFunction tf;
    std::optional<Shading> shading; // none: the lens shades as the primary TF
};

// The lens presets, read from resources/presets/lens.json; an entry that
// does not parse is skipped with a warning.
QList<LensPreset> lensPresets();

// The virtual lens (DESIGN.md, "Inspection tools"): on/off, a preset, and
// an editor for the lens TF's opacity and colour points. The add/remove
// buttons act on the table shown; choosing a preset turns the lens on
// (picking one means "show me this"). An edit that does not make a valid TF is
// refused with a message and nothing is emitted; the last valid TF stays.
// Setters never emit; lensChanged reports what the user changed.
class LensDock : public QDockWidget {
    Q_OBJECT
  public:
    explicit LensDock(QWidget* parent = nullptr);

    // The lens TF, nullopt while the lens is off.
    std::optional<TransferFunction> lens() const;
    // The TF in the editor, whether the lens is on or not.
    TransferFunction transferFunction() const { return m_tf; }
    // nullopt turns the lens off and keeps the editor as it is.
    void setLens(std::optional<TransferFunction> tf);
    // A starting point for the editor while the lens is off (a primary
    // preset); the lens, when on, keeps its own TF. Does not emit.
    void offerStartingTransferFunction(const TransferFunction& tf);
    // The shading the lens is cast with: the last preset's (none: the
    // primary's). Edits of the tables keep it.
    std::optional<Shading> lensShading() const { return m_shading; }
    void setLensShading(std::optional<Shading> shading) { m_shading = shading; }
    // The lens' own blend mode (lensBlendCombo); none: the view's.
    std::optional<Blend> lensBlend() const;
    void setLensBlend(std::optional<Blend> blend);
    // The message of the last refused edit; empty when the editor is valid.
    QString errorText() const;

  signals:
    void lensChanged(std::optional<fovea::TransferFunction> tf);

  private:
    QWidget* buildEditor(QWidget* parent);
    void connectControls();
    void fillTables(const TransferFunction& tf);
    void applyPreset(int index);
    void onTableEdited();
    void addPoint();
    void removePoints();
    void showError(const QString& message);
    void showMatchingPreset();
    void emitLens();
    QTableWidget* currentTable() const;

    QCheckBox* m_enabled;
    QComboBox* m_presets;
    QComboBox* m_blend;
    QTabWidget* m_tabs;
    QTableWidget* m_opacity;
    QTableWidget* m_color;
    QPushButton* m_add;
    QPushButton* m_remove;
    QLabel* m_error;
    QList<LensPreset> m_presetList;
    TransferFunction m_tf;
    std::optional<Shading> m_shading;
};

} // namespace fovea
