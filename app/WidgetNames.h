#pragma once

#include <QString>

namespace fovea {

// Gives a widget its stable objectName and the same accessibleName, which
// GUI tests and outside automation find it by (DESIGN.md, "Automation").
template <typename W> W* named(W* widget, const QString& name) {
    widget->setObjectName(name);
    widget->setAccessibleName(name);
    return widget;
}

} // namespace fovea
