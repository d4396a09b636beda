#include "BlendCombo.h"

#include "WidgetNames.h"

#include <QComboBox>
#include <QSignalBlocker>

namespace fovea {
namespace {

constexpr int AsTheView = -1;

} // namespace

QComboBox* makeBlendCombo(QWidget* parent, const QString& objectName, bool asTheView) {
    auto* combo = named(new QComboBox(parent), objectName);
    if (asTheView)
        combo->addItem(QObject::tr("As the view"), AsTheView);
    combo->addItem(QObject::tr("Composite (volume rendering)"), int(Blend::Composite));
    combo->addItem(QObject::tr("Maximum intensity (MIP)"), int(Blend::Mip));
    combo->addItem(QObject::tr("Minimum intensity (MinIP)"), int(Blend::MinIp));
    combo->addItem(QObject::tr("Mean intensity"), int(Blend::Average));
    combo->setToolTip(QObject::tr("How a ray's samples make its pixel: composited, or the ray's maximum, minimum "
                                  "or mean value through the transfer function (never shaded)"));
    return combo;
}

std::optional<Blend> chosenBlend(const QComboBox& combo) {
    const int data = combo.currentData().toInt();
    if (data == AsTheView)
        return std::nullopt;
    return Blend(data);
}

void showBlend(QComboBox& combo, std::optional<Blend> blend) {
    const QSignalBlocker blocker(&combo);
    const int index = combo.findData(blend ? int(*blend) : AsTheView);
    combo.setCurrentIndex(index >= 0 ? index : 0);
}

} // namespace fovea
