#include "ReplayCsv.h"

#include <cmath>
#include <optional>

namespace fovea {
namespace {

// A finite number, or nothing.
std::optional<double> number(const QString& field) {
    bool ok = false;
    const double v = field.toDouble(&ok);
    if (!ok || !std::isfinite(v))
        return std::nullopt;
    return v;
}

std::optional<bool> flag(const QString& field) {
    const QString f = field.toLower();
    if (f == QLatin1String("1") || f == QLatin1String("true"))
        return true;
    if (f == QLatin1String("0") || f == QLatin1String("false"))
        return false;
    return std::nullopt;
}

QStringList fieldsOf(const QByteArray& line) {
    QStringList fields = QString::fromUtf8(line).split(QLatin1Char(','));
    for (QString& f : fields)
        f = f.trimmed();
    return fields;
}

// Parses one data row; returns the reason when it is not a sample.
QString parseRow(const QStringList& f, double lastT, GazeSample* s) {
    if (f.size() != 4)
        return QStringLiteral("expected 4 fields (t,x,y,valid), got %1").arg(f.size());
    const auto t = number(f[0]);
    if (!t)
        return QStringLiteral("t is not a number: '%1'").arg(f[0]);
    if (*t < lastT)
        return QStringLiteral("t goes back in time (%1 after %2)").arg(*t).arg(lastT);
    const auto valid = flag(f[3]);
    if (!valid)
        return QStringLiteral("valid must be 1, 0, true or false: '%1'").arg(f[3]);
    const auto x = number(f[1]);
    const auto y = number(f[2]);
    // An invalid sample's position does not matter and may be left empty.
    if (*valid && (!x || !y))
        return QStringLiteral("x and y must be numbers: '%1', '%2'").arg(f[1], f[2]);
    *s = GazeSample{*t, x.value_or(0.5), y.value_or(0.5), *valid};
    return {};
}

QByteArray chopLineEnd(QByteArray line) {
    while (line.endsWith('\n') || line.endsWith('\r'))
        line.chop(1);
    return line;
}

} // namespace

ReplayCsv parseReplayCsv(QIODevice& device) {
    ReplayCsv csv;
    const QByteArray header = chopLineEnd(device.readLine()).trimmed();
    if (fieldsOf(header) != QStringList{"t", "x", "y", "valid"}) {
        csv.fatal = QStringLiteral("line 1: expected the header 't,x,y,valid', got '%1'")
                        .arg(QString::fromUtf8(header.left(80)));
        return csv;
    }
    double lastT = -INFINITY;
    for (int lineNumber = 2; !device.atEnd(); ++lineNumber) {
        const QByteArray line = chopLineEnd(device.readLine());
        if (line.trimmed().isEmpty())
            continue;
        GazeSample s;
        if (const QString why = parseRow(fieldsOf(line), lastT, &s); !why.isEmpty()) {
            csv.errors << QStringLiteral("line %1: %2").arg(lineNumber).arg(why);
            continue;
        }
        lastT = s.t;
        csv.samples << s;
    }
    return csv;
}

} // namespace fovea
