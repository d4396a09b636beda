#include "WindowLevelDock.h"

#include "PresetFile.h"
#include "WidgetNames.h"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFormLayout>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QSignalBlocker>

namespace fovea {

QList<WindowPreset> windowPresets() {
    QList<WindowPreset> presets;
    for (const QJsonValue& v : readPresetFile("windows")) {
        const QJsonObject o = v.toObject();
        presets.append({o["name"].toString(), {o["level"].toDouble(), o["width"].toDouble()}});
    }
    return presets;
}

WindowLevelDock::WindowLevelDock(QWidget* parent) : QDockWidget(tr("Window/Level"), parent) {
    named(this, "windowLevelDock");
    auto* body = new QWidget(this);
    auto* form = new QFormLayout(body);
    m_presets = named(new QComboBox(body), "windowPresetCombo");
    m_presets->addItem(tr("Custom"));
    for (const WindowPreset& p : windowPresets())
        m_presets->addItem(QStringLiteral("%1 (%2/%3)").arg(p.name).arg(p.window.level).arg(p.window.width),
                           QVariant::fromValue(QPointF(p.window.level, p.window.width)));
    m_level = named(new QDoubleSpinBox(body), "levelSpinBox");
    m_level->setRange(-4000, 8000);
    m_level->setSuffix(" HU");
    m_width = named(new QDoubleSpinBox(body), "widthSpinBox");
    m_width->setRange(1, 12000);
    m_width->setSuffix(" HU");
    form->addRow(tr("Preset"), m_presets);
    form->addRow(tr("Level"), m_level);
    form->addRow(tr("Width"), m_width);
    setWidget(body);
    setWindow({50, 350});

    connect(m_presets, &QComboBox::activated, this, [this](int index) {
        const QVariant preset = m_presets->itemData(index);
        if (!preset.isValid())
            return;
        const QPointF lw = preset.toPointF();
        setWindow({lw.x(), lw.y()});
        emitWindow();
    });
    connect(m_level, &QDoubleSpinBox::valueChanged, this, &WindowLevelDock::emitWindow);
    connect(m_width, &QDoubleSpinBox::valueChanged, this, &WindowLevelDock::emitWindow);
}

WindowLevel WindowLevelDock::window() const { return {m_level->value(), m_width->value()}; }

void WindowLevelDock::setWindow(WindowLevel window) {
    const QSignalBlocker a(m_level), b(m_width), c(m_presets);
    m_level->setValue(window.level);
    m_width->setValue(window.width);
    showMatchingPreset();
}

void WindowLevelDock::showMatchingPreset() {
    const QSignalBlocker blocker(m_presets);
    const QPointF now(m_level->value(), m_width->value());
    int match = 0; // "Custom"
    for (int i = 1; i < m_presets->count() && match == 0; ++i)
        if (m_presets->itemData(i).toPointF() == now)
            match = i;
    m_presets->setCurrentIndex(match);
}

void WindowLevelDock::emitWindow() {
    showMatchingPreset();
    emit windowChanged(window());
}

} // namespace fovea
