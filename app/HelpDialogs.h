#pragma once

#include <QString>

class QWidget;

namespace fovea {

// Help → Keyboard and Mouse: the view's bindings, as a table.
QString bindingsText();
// Help → About: Fovea's version, the libraries it is built on, the GPU.
QString aboutText(const QString& glRenderer);
// A non-modal message box with `objectName` (tests and automation find it
// by name; it deletes itself when closed).
void showHelpDialog(QWidget* parent, const QString& objectName, const QString& title, const QString& html);

} // namespace fovea
