#include "ShadingGroup.h"

#include "Scene.h"
#include "WidgetNames.h"

#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QSettings>
#include <QSignalBlocker>

namespace fovea {

ShadingGroup::ShadingGroup(QWidget* parent) : QGroupBox(tr("Shading"), parent) {
    named(this, "shadingGroup");
    setCheckable(true);
    auto* form = new QFormLayout(this);
    m_ambient = term("shadingAmbientSpinBox", 0, 1, 0.05);
    m_diffuse = term("shadingDiffuseSpinBox", 0, 1, 0.05);
    m_specular = term("shadingSpecularSpinBox", 0, 1, 0.05);
    m_specularPower = term("shadingSpecularPowerSpinBox", 1, SceneLimits::MaxSpecularPower, 1);
    m_specularPower->setDecimals(1);
    form->addRow(tr("Ambient"), m_ambient);
    form->addRow(tr("Diffuse"), m_diffuse);
    form->addRow(tr("Specular"), m_specular);
    form->addRow(tr("Specular power"), m_specularPower);
    setShading(Shading{});
    connect(this, &QGroupBox::toggled, this, [this] { emit shadingChanged(shading()); });
}

QDoubleSpinBox* ShadingGroup::term(const QString& name, double lo, double hi, double step) {
    auto* box = named(new QDoubleSpinBox(this), name);
    box->setRange(lo, hi);
    box->setDecimals(2);
    box->setSingleStep(step);
    connect(box, &QDoubleSpinBox::valueChanged, this, [this] { emit shadingChanged(shading()); });
    return box;
}

Shading ShadingGroup::shading() const {
    Shading s;
    s.enabled = isChecked();
    s.ambient = m_ambient->value();
    s.diffuse = m_diffuse->value();
    s.specular = m_specular->value();
    s.specularPower = m_specularPower->value();
    return s;
}

void ShadingGroup::setShading(const Shading& s) {
    const QSignalBlocker a(this), b(m_ambient), c(m_diffuse), d(m_specular), e(m_specularPower);
    setChecked(s.enabled);
    m_ambient->setValue(s.ambient);
    m_diffuse->setValue(s.diffuse);
    m_specular->setValue(s.specular);
    m_specularPower->setValue(s.specularPower);
}

Shading savedShading() {
    QSettings settings;
    const Shading defaults;
    Shading s;
    const auto term = [&](const char* key, double fallback, double lo, double hi) {
        const double v = settings.value(QStringLiteral("render/shading/") + key, fallback).toDouble();
        return v >= lo && v <= hi ? v : fallback; // a hand-edited settings file is input too
    };
    s.enabled = settings.value("render/shading/enabled", defaults.enabled).toBool();
    s.ambient = term("ambient", defaults.ambient, 0, 1);
    s.diffuse = term("diffuse", defaults.diffuse, 0, 1);
    s.specular = term("specular", defaults.specular, 0, 1);
    s.specularPower = term("specularPower", defaults.specularPower, 1, SceneLimits::MaxSpecularPower);
    return s;
}

void saveShading(const Shading& s) {
    QSettings settings;
    settings.setValue("render/shading/enabled", s.enabled);
    settings.setValue("render/shading/ambient", s.ambient);
    settings.setValue("render/shading/diffuse", s.diffuse);
    settings.setValue("render/shading/specular", s.specular);
    settings.setValue("render/shading/specularPower", s.specularPower);
}

} // namespace fovea
