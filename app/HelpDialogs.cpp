#include "HelpDialogs.h"

#include "LibraryVersions.h"
#include "Version.h"

#include <QMessageBox>

namespace fovea {

QString bindingsText() {
    const char* rows[][2] = {
        {"Left drag (outside the ROI)", "Rotate"},
        {"Middle drag, Shift+left drag", "Pan"},
        {"Right drag, wheel", "Zoom"},
        {"Drag inside the ROI", "Move the ROI"},
        {"Drag the ROI's edges or corners, Ctrl+wheel", "Resize the ROI"},
        {"L", "ROI on / off"},
        {"R", "Reset the camera (anterior view)"},
        {"Ctrl+1 … Ctrl+6", "Anterior, posterior, left, right, superior, inferior view"},
        {"Ctrl+Shift+L", "3D + slices layout on / off"},
        {"Ctrl+Z, Ctrl+Shift+Z", "Undo, redo a transfer-function edit"},
        {"Left click in the 3-D view (slice layout)", "Put the crosshair on what the pixel shows"},
        {"Left click or drag in a slice", "Move the crosshair in that plane"},
        {"Wheel, Up / Down, PageUp / PageDown in a slice", "Page one slice"},
        {"Shift+left drag in a slice", "Measure a distance in mm (Esc clears it)"},
        {"Ctrl+wheel in a slice", "Zoom about the cursor"},
        {"Middle drag in a slice", "Pan"},
        {"Right drag in a slice", "Window the slices: across is the width, down raises the level"},
        {"Double click in a slice", "Fit the slice to the view again"},
        {"Left drag on a crop outline's edge in a slice", "Move that face of the crop box"},
        {"Left drag on a crop face's handle in the 3-D view", "Move that face"},
        {"Left drag on a clip plane's centre / normal tip in the 3-D view", "Move it along its normal / turn it"},
        {"Left drag on a crosshair line's handle in a slice", "Tilt the other two planes about this view's normal (oblique MPR)"},
        {"Ctrl+Shift+A, or a slice's Axes button", "Turn the slice planes back to the acquisition axes"},
    };
    QString html = QStringLiteral("<table cellpadding='3'>");
    for (const auto& row : rows)
        html += QStringLiteral("<tr><td><b>%1</b></td><td>%2</td></tr>")
                    .arg(QObject::tr(row[0]).toHtmlEscaped(), QObject::tr(row[1]).toHtmlEscaped());
    return html + QStringLiteral("</table>");
}

QString aboutText(const QString& glRenderer) {
    return QObject::tr("<h3>Fovea %1</h3>"
                       "<p>Hybrid CPU–GPU volume ray casting of CT and MR at full resolution.</p>"
                       "<table cellpadding='2'>"
                       "<tr><td>Qt</td><td>%2</td></tr>"
                       "<tr><td>DCMTK</td><td>%3</td></tr>"
                       "<tr><td>ITK</td><td>%4</td></tr>"
                       "<tr><td>VTK</td><td>%5 (the benchmarks' baseline)</td></tr>"
                       "<tr><td>OpenGL renderer</td><td>%6</td></tr>"
                       "</table>")
        .arg(QStringLiteral(FOVEA_VERSION), QString::fromLatin1(qVersion()),
             QString::fromStdString(dcmtkVersion()), QString::fromStdString(itkVersion()),
             QStringLiteral(FOVEA_VTK_VERSION),
             glRenderer.isEmpty() ? QObject::tr("not known yet (open a volume)") : glRenderer.toHtmlEscaped());
}

void showHelpDialog(QWidget* parent, const QString& objectName, const QString& title, const QString& html) {
    auto* box = new QMessageBox(QMessageBox::Information, title, html, QMessageBox::Close, parent);
    box->setObjectName(objectName);
    box->setAccessibleName(objectName);
    box->setTextFormat(Qt::RichText);
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->open();
}

} // namespace fovea
