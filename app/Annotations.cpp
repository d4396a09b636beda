#include "Annotations.h"

#include <QCoreApplication>
#include <QPainter>
#include <QRectF>

namespace fovea {

QString personName(const QString& dicom) {
    QStringList parts = dicom.split('^');
    while (parts.size() > 2)
        parts.removeLast();
    return parts.size() == 2 && !parts[1].isEmpty() ? parts[1] + " " + parts[0] : parts.value(0);
}

QString dicomDate(const QString& yyyymmdd) {
    return yyyymmdd.size() == 8
               ? yyyymmdd.left(4) + "-" + yyyymmdd.mid(4, 2) + "-" + yyyymmdd.mid(6, 2)
               : yyyymmdd;
}

QStringList patientLines(const StudyLabel& s, bool anonymise) {
    if (anonymise)
        return {QCoreApplication::translate("Annotations", "Anonymised")};
    QStringList lines;
    if (!s.patientName.isEmpty())
        lines << personName(s.patientName);
    if (!s.patientId.isEmpty())
        lines << QCoreApplication::translate("Annotations", "ID %1").arg(s.patientId);
    QStringList born;
    if (!s.patientSex.isEmpty())
        born << QCoreApplication::translate("Annotations", "sex %1").arg(s.patientSex);
    if (!s.patientBirthDate.isEmpty())
        born << QCoreApplication::translate("Annotations", "born %1")
                    .arg(dicomDate(s.patientBirthDate));
    if (!born.isEmpty())
        lines << born.join(", ");
    return lines;
}

QStringList studyLines(const StudyLabel& s, bool anonymise) {
    QStringList lines;
    QStringList study;
    if (!anonymise && !s.studyDate.isEmpty())
        study << dicomDate(s.studyDate);
    if (!s.studyDescription.isEmpty())
        study << s.studyDescription;
    if (!study.isEmpty())
        lines << study.join("  ");
    QStringList series;
    if (!s.modality.isEmpty())
        series << s.modality;
    if (!s.seriesDescription.isEmpty())
        series << s.seriesDescription;
    if (!series.isEmpty())
        lines << series.join("  ");
    return lines;
}

QString windowTitleFor(const StudyLabel& s, bool anonymise) {
    QStringList parts{QStringLiteral("Fovea")};
    if (anonymise)
        parts << QCoreApplication::translate("Annotations", "anonymised");
    else if (!s.patientName.isEmpty() || !s.patientId.isEmpty())
        parts << QStringLiteral("%1 (%2)").arg(personName(s.patientName), s.patientId);
    const QString what = s.studyDescription.isEmpty() ? s.seriesDescription : s.studyDescription;
    if (!what.isEmpty())
        parts << what;
    return parts.join(QStringLiteral(" — "));
}

void drawCornerText(QPainter& painter, const QRectF& area, const CornerText& text, double margin) {
    const QRectF inner = area.adjusted(margin, margin, -margin, -margin);
    auto corner = [&](const QStringList& lines, Qt::Alignment align) {
        if (lines.isEmpty())
            return;
        const QString block = lines.join('\n');
        painter.setPen(QColor(0, 0, 0, 200)); // a shadow keeps it readable on bone
        painter.drawText(inner.translated(1, 1), int(align), block);
        painter.setPen(QColor(235, 235, 235));
        painter.drawText(inner, int(align), block);
    };
    corner(text.topLeft, Qt::AlignLeft | Qt::AlignTop);
    corner(text.topRight, Qt::AlignRight | Qt::AlignTop);
    corner(text.bottomLeft, Qt::AlignLeft | Qt::AlignBottom);
    corner(text.bottomRight, Qt::AlignRight | Qt::AlignBottom);
}

} // namespace fovea
