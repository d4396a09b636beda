#include "TransferFunctionDock.h"

#include "TransferFunctionEditor.h"
#include "WidgetNames.h"

#include <QComboBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QInputDialog>
#include <QMenu>
#include <QSignalBlocker>
#include <QToolButton>
#include <QVBoxLayout>

namespace fovea {

TransferFunctionDock::TransferFunctionDock(QWidget* parent)
    : QDockWidget(tr("Transfer Function"), parent), m_builtIn(volumeRenderingPresets()) {
    named(this, "transferFunctionDock");
    auto* body = new QWidget(this);
    auto* layout = new QVBoxLayout(body);
    auto* form = new QFormLayout;
    layout->addLayout(form);
    m_presetBox = named(new QComboBox(body), "vrPresetCombo");
    m_presetBox->setToolTip(tr("Volume-rendering presets: the built-in ones, then yours"));
    auto* row = new QHBoxLayout;
    row->addWidget(m_presetBox, 1);
    row->addWidget(makePresetMenu(body));
    m_editor = named(new TransferFunctionEditor(body), "tfEditor");
    form->addRow(tr("Preset"), row);
    m_editor->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
    layout->addWidget(m_editor, 1); // the editor takes the dock's height
    setWidget(body);
    if (const QString error = m_user.load(); !error.isEmpty())
        qWarning("user presets: %s", qPrintable(error)); // the window's status bar is not there yet
    listPresets();
    connect(m_presetBox, &QComboBox::activated, this, &TransferFunctionDock::choosePreset);
    connect(m_editor, &TransferFunctionEditor::edited, this, [this](const TransferFunction& tf) {
        showMatchingPreset();
        emit transferFunctionChanged(tf);
    });
}

QToolButton* TransferFunctionDock::makePresetMenu(QWidget* parent) {
    auto* button = named(new QToolButton(parent), "vrPresetMenuButton");
    button->setText(tr("Presets"));
    button->setToolTip(tr("Save, rename, delete, import or export your presets"));
    button->setPopupMode(QToolButton::InstantPopup);
    auto* menu = new QMenu(button);
    auto action = [&](const char* name, const QString& text, auto run) {
        QAction* a = menu->addAction(text);
        a->setObjectName(QLatin1String(name));
        connect(a, &QAction::triggered, this, run);
        return a;
    };
    action("vrPresetSaveAction", tr("Save as Preset…"), [this] {
        bool ok = false;
        const QString name = QInputDialog::getText(this, tr("Save as Preset"), tr("Name of the new preset:"),
                                                   QLineEdit::Normal, QString(), &ok);
        if (ok)
            saveUserPreset(name);
    });
    m_renameAction = action("vrPresetRenameAction", tr("Rename…"), [this] {
        const VolumeRenderingPreset* chosen = chosenUserPreset();
        bool ok = false;
        const QString name = chosen ? QInputDialog::getText(this, tr("Rename Preset"), tr("New name:"),
                                                            QLineEdit::Normal, chosen->name, &ok)
                                    : QString();
        if (ok)
            renameUserPreset(chosen->name, name);
    });
    m_deleteAction = action("vrPresetDeleteAction", tr("Delete"), [this] {
        if (const VolumeRenderingPreset* chosen = chosenUserPreset())
            deleteUserPreset(chosen->name);
    });
    menu->addSeparator();
    action("vrPresetImportAction", tr("Import…"), [this] {
        const QString file = QFileDialog::getOpenFileName(this, tr("Import Presets"), QString(),
                                                          tr("Preset lists (*.json)"));
        if (!file.isEmpty())
            importPresets(file);
    });
    action("vrPresetExportAction", tr("Export…"), [this] {
        const QString file = QFileDialog::getSaveFileName(this, tr("Export Presets"), QStringLiteral("presets.json"),
                                                          tr("Preset lists (*.json)"));
        if (!file.isEmpty())
            exportPresets(file);
    });
    button->setMenu(menu);
    return button;
}

void TransferFunctionDock::choosePreset(int index) {
    if (index < 1 || index > m_presets.size())
        return;
    const VolumeRenderingPreset preset = m_presets[index - 1]; // a copy: the slots may relist
    m_editor->setTransferFunction(preset.tf);
    showMatchingPreset();
    emit transferFunctionChanged(preset.tf);
    emit presetChosen(preset.tf);
    emit presetBlendChosen(preset.blend);
    if (preset.shaded)
        emit presetShadingChosen(*preset.shaded);
}

void TransferFunctionDock::listPresets() {
    m_presets = m_builtIn + m_user.presets();
    const QSignalBlocker block(m_presetBox);
    m_presetBox->clear();
    m_presetBox->addItem(tr("Custom"));
    for (int i = 0; i < m_presets.size(); ++i) {
        const VolumeRenderingPreset& p = m_presets[i];
        const QString kind = i >= m_builtIn.size() ? tr("yours") : p.modality.isEmpty() ? tr("any") : p.modality;
        m_presetBox->addItem(QStringLiteral("%1 (%2)").arg(p.name, kind));
        m_presetBox->setItemData(i + 1, p.name, Qt::ToolTipRole);
    }
    showMatchingPreset();
}

const VolumeRenderingPreset* TransferFunctionDock::chosenUserPreset() const {
    const int at = m_presetBox->currentIndex() - 1 - int(m_builtIn.size());
    return at >= 0 && at < m_user.presets().size() ? &m_user.presets()[at] : nullptr;
}

void TransferFunctionDock::setLook(const QString& modality, Blend blend, bool shaded) {
    m_modality = modality;
    m_blend = blend;
    m_shaded = shaded;
}

QString TransferFunctionDock::report(const QString& error, const QString& done) {
    listPresets();
    emit message(error.isEmpty() ? done : tr("Presets: %1").arg(error));
    return error;
}

QString TransferFunctionDock::saveUserPreset(const QString& name) {
    const QString error =
        m_user.save({name, m_modality, m_editor->transferFunction(), false, m_blend, std::optional(m_shaded)});
    return report(error, tr("Saved the preset '%1'").arg(name.trimmed()));
}

QString TransferFunctionDock::renameUserPreset(const QString& from, const QString& to) {
    return report(m_user.rename(from, to), tr("Renamed the preset '%1' to '%2'").arg(from, to.trimmed()));
}

QString TransferFunctionDock::deleteUserPreset(const QString& name) {
    return report(m_user.remove(name), tr("Deleted the preset '%1'").arg(name));
}

QString TransferFunctionDock::importPresets(const QString& file) {
    int imported = 0;
    QStringList skipped;
    const QString error = m_user.importFrom(file, &imported, &skipped);
    QString done = tr("Imported %n preset(s) from %1", "", imported).arg(file);
    if (!skipped.isEmpty())
        done += tr("; skipped %1").arg(skipped.join(QStringLiteral("; ")));
    return report(error, done);
}

QString TransferFunctionDock::exportPresets(const QString& file) {
    return report(m_user.exportTo(file), tr("Exported %n preset(s) to %1", "", int(m_user.presets().size())).arg(file));
}

void TransferFunctionDock::setTransferFunction(const TransferFunction& tf) {
    m_editor->setTransferFunction(tf);
    showMatchingPreset();
}

std::optional<TransferFunction> TransferFunctionDock::defaultFor(const QString& modality) const {
    for (const VolumeRenderingPreset& p : m_presets)
        if (p.isDefault && p.modality == modality)
            return p.tf;
    return std::nullopt;
}

std::optional<bool> TransferFunctionDock::defaultShadingFor(const QString& modality) const {
    for (const VolumeRenderingPreset& p : m_presets)
        if (p.isDefault && p.modality == modality)
            return p.shaded;
    return std::nullopt;
}

TransferFunction TransferFunctionDock::transferFunction() const { return m_editor->transferFunction(); }

void TransferFunctionDock::setHistogram(VolumeHistogram histogram) { m_editor->setHistogram(std::move(histogram)); }

void TransferFunctionDock::showMatchingPreset() {
    const QSignalBlocker block(m_presetBox);
    int index = 0;
    for (int i = 0; i < m_presets.size(); ++i)
        if (m_presets[i].tf == m_editor->transferFunction())
            index = i + 1;
    m_presetBox->setCurrentIndex(index);
    const bool user = chosenUserPreset() != nullptr;
    if (m_renameAction) {
        m_renameAction->setEnabled(user);
        m_deleteAction->setEnabled(user);
    }
}

} // namespace fovea
