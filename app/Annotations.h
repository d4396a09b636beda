#pragma once

// The text in a view's corners: whose study it is (docs/DESIGN.md,
// "Annotations"), drawn over the 3-D view and the slice views.

#include "VolumeLoader.h"

#include <QStringList>

class QPainter;
class QRectF;

namespace fovea {

struct CornerText {
    QStringList topLeft, topRight, bottomLeft, bottomRight;
    bool empty() const {
        return topLeft.isEmpty() && topRight.isEmpty() && bottomLeft.isEmpty() &&
               bottomRight.isEmpty();
    }
    friend bool operator==(const CornerText&, const CornerText&) = default;
};

// "Doe^Jane" as a person reads it ("Jane Doe"); "20240131" as 2024-01-31.
QString personName(const QString& dicom);
QString dicomDate(const QString& yyyymmdd);

// The patient's lines (name, ID, sex and birth date) and the study's (date
// and description, series and modality). Anonymised, the patient's lines
// say only that, and the study keeps no date.
QStringList patientLines(const StudyLabel& study, bool anonymise);
QStringList studyLines(const StudyLabel& study, bool anonymise);
// "Fovea — Jane Doe (P001) — CT abdomen"; anonymised, no name or ID.
QString windowTitleFor(const StudyLabel& study, bool anonymise);

// Each corner's lines, inside `area` by `margin`, white on a dark shadow.
void drawCornerText(QPainter& painter, const QRectF& area, const CornerText& text,
                    double margin = 6);

} // namespace fovea
