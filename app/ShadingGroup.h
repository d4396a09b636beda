#pragma once

#include "Shading.h"

#include <QGroupBox>

class QDoubleSpinBox;

namespace fovea {

// The Shading group of the Rendering dock: on/off (the group's check box)
// and VTK's four terms. setShading never emits; shadingChanged reports
// what the user changed.
class ShadingGroup : public QGroupBox {
    Q_OBJECT
  public:
    explicit ShadingGroup(QWidget* parent = nullptr);
    Shading shading() const;
    void setShading(const Shading& shading);

  signals:
    void shadingChanged(const fovea::Shading& shading);

  private:
    QDoubleSpinBox* term(const QString& name, double lo, double hi, double step);

    QDoubleSpinBox* m_ambient;
    QDoubleSpinBox* m_diffuse;
    QDoubleSpinBox* m_specular;
    QDoubleSpinBox* m_specularPower;
};

// The shading the workstation starts with (QSettings "render/shading/..."),
// and the place it keeps the user's last choice.
Shading savedShading();
void saveShading(const Shading& shading);

} // namespace fovea
