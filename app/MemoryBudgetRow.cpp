#include "MemoryBudgetRow.h"

#include "Scene.h"
#include "Volume.h"
#include "WidgetNames.h"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QSettings>
#include <QSignalBlocker>

namespace fovea {
namespace {

const QString SettingKey = QStringLiteral("memory/budgetMiB");

double mibOf(int64_t bytes) {
    return double(bytes) / double(1 << 20);
}

} // namespace

MemoryBudgetRow::MemoryBudgetRow(QWidget* parent) : QWidget(parent) {
    auto* layout = new QHBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    m_budget = named(new QDoubleSpinBox(this), "memoryBudgetSpinBox");
    m_budget->setRange(64, SceneLimits::MaxMemoryBudgetMiB);
    m_budget->setDecimals(0);
    m_budget->setSingleStep(1024);
    m_budget->setSuffix(" MiB");
    m_automatic = named(new QCheckBox(tr("¼ of RAM left free"), this), "memoryBudgetAutoCheckBox");
    const QString why =
        tr("Voxels beyond this live in the volume cache on disk and are read as the view needs "
           "them. Applies to the next volume opened; a scene's own budget wins.");
    m_budget->setToolTip(why);
    m_automatic->setToolTip(why);
    layout->addWidget(m_budget, 1);
    layout->addWidget(m_automatic);
    showSetting();
    connect(m_budget, &QDoubleSpinBox::valueChanged, this, &MemoryBudgetRow::store);
    connect(m_automatic, &QCheckBox::toggled, this, &MemoryBudgetRow::store);
}

void MemoryBudgetRow::showSetting() {
    const QSignalBlocker a(m_budget), b(m_automatic);
    const double mib = QSettings().value(SettingKey, 0.0).toDouble();
    const bool set =
        mib >= SceneLimits::MinMemoryBudgetMiB && mib <= SceneLimits::MaxMemoryBudgetMiB;
    m_automatic->setChecked(!set);
    m_budget->setValue(set ? mib : mibOf(defaultMemoryBudgetBytes()));
    m_budget->setEnabled(set);
}

void MemoryBudgetRow::store() {
    if (m_automatic->isChecked())
        QSettings().remove(SettingKey);
    else
        QSettings().setValue(SettingKey, m_budget->value());
    showSetting();
}

} // namespace fovea
