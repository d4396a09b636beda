#include "TransferFunctionDock.h"

#include "TransferFunctionEditor.h"
#include "PresetFile.h"
#include "WidgetNames.h"

#include <QComboBox>
#include <QFile>
#include <QFormLayout>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QSignalBlocker>
#include <QVBoxLayout>

namespace fovea {

QList<VolumeRenderingPreset> volumeRenderingPresets() {
    QList<VolumeRenderingPreset> presets;
    for (const QJsonValue& v : readPresetFile("volume-rendering")) {
        const QJsonObject o = v.toObject();
        QString error;
        QJsonObject points;
        points["opacity"] = o["opacity"];
        points["color"] = o["color"];
        const auto blend = blendFromName(o["blend"].toString(QStringLiteral("composite")).toStdString());
        if (!blend)
            error = QStringLiteral("\"blend\" must be composite, mip, minip or average");
        if (o.contains("shading") && !o["shading"].isBool())
            error = QStringLiteral("\"shading\" must be true or false");
        const auto tf = blend && error.isEmpty() ? TransferFunction::fromJson(points, &error) : std::nullopt;
        const std::optional<bool> shaded = o.contains("shading") ? std::optional(o["shading"].toBool()) : std::nullopt;
        if (tf)
            presets.append({o["name"].toString(), o["modality"].toString(), *tf, o["default"].toBool(), *blend, shaded});
        else
            qWarning("volume-rendering preset '%s' skipped: %s", qPrintable(o["name"].toString()), qPrintable(error));
    }
    return presets;
}

TransferFunctionDock::TransferFunctionDock(QWidget* parent)
    : QDockWidget(tr("Transfer Function"), parent), m_presets(volumeRenderingPresets()) {
    named(this, "transferFunctionDock");
    auto* body = new QWidget(this);
    auto* layout = new QVBoxLayout(body);
    auto* form = new QFormLayout;
    layout->addLayout(form);
    m_presetBox = named(new QComboBox(body), "vrPresetCombo");
    m_presetBox->addItem(tr("Custom"));
    for (const VolumeRenderingPreset& p : m_presets)
        m_presetBox->addItem(QStringLiteral("%1 (%2)").arg(p.name, p.modality));
    m_editor = named(new TransferFunctionEditor(body), "tfEditor");
    form->addRow(tr("Preset"), m_presetBox);
    m_editor->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
    layout->addWidget(m_editor, 1); // the editor takes the dock's height
    setWidget(body);
    connect(m_presetBox, &QComboBox::activated, this, [this](int index) {
        if (index < 1 || index > m_presets.size())
            return;
        const VolumeRenderingPreset& preset = m_presets[index - 1];
        m_editor->setTransferFunction(preset.tf);
        emit transferFunctionChanged(preset.tf);
        emit presetChosen(preset.tf);
        emit presetBlendChosen(preset.blend);
        if (preset.shaded)
            emit presetShadingChosen(*preset.shaded);
    });
    connect(m_editor, &TransferFunctionEditor::edited, this, [this](const TransferFunction& tf) {
        showMatchingPreset();
        emit transferFunctionChanged(tf);
    });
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
}

} // namespace fovea
