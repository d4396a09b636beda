#pragma once

#include "Blend.h"

#include <optional>

class QComboBox;
class QString;
class QWidget;

namespace fovea {

// A combo box of the blend modes (composite, MIP, MinIP, mean), named for
// automation; with `asTheView` its first item, "As the view", stands for
// no mode of its own (the lens follows the view's).
QComboBox* makeBlendCombo(QWidget* parent, const QString& objectName, bool asTheView = false);
// The mode chosen; none for "As the view".
std::optional<Blend> chosenBlend(const QComboBox& combo);
// Shows `blend` (none: "As the view") without emitting.
void showBlend(QComboBox& combo, std::optional<Blend> blend);

} // namespace fovea
