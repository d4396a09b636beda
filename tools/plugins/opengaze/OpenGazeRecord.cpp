#include "OpenGazeRecord.h"

#include <QXmlStreamReader>

#include <cmath>

namespace fovea {
namespace {

QString quoted(const QByteArray& line) {
    constexpr qsizetype Shown = 80;
    return QLatin1Char('\'') + QString::fromUtf8(line.left(Shown)) +
           (line.size() > Shown ? QStringLiteral("…'") : QStringLiteral("'"));
}

OpenGazeRecord malformed(const QString& why) {
    OpenGazeRecord r;
    r.kind = OpenGazeRecord::Kind::Malformed;
    r.why = why;
    return r;
}

bool finiteNumber(const QXmlStreamAttributes& a, QLatin1String name, double* value) {
    bool ok = false;
    *value = a.value(name).toDouble(&ok);
    return ok && std::isfinite(*value);
}

// A REC carries only the fields that were enabled; one without FPOG
// fields (before our SET is acknowledged) is no gaze sample, not an error.
OpenGazeRecord gazeRecord(const QXmlStreamAttributes& a, const QByteArray& line) {
    OpenGazeRecord r;
    if (!a.hasAttribute(QLatin1String("FPOGX")) && !a.hasAttribute(QLatin1String("FPOGY")))
        return r;
    if (!finiteNumber(a, QLatin1String("FPOGX"), &r.x) || !finiteNumber(a, QLatin1String("FPOGY"), &r.y))
        return malformed(QStringLiteral("FPOGX/FPOGY are not numbers in %1").arg(quoted(line)));
    const QStringView v = a.value(QLatin1String("FPOGV"));
    if (v != QLatin1String("0") && v != QLatin1String("1"))
        return malformed(QStringLiteral("FPOGV is not 0 or 1 in %1").arg(quoted(line)));
    r.kind = OpenGazeRecord::Kind::Gaze;
    r.valid = v == QLatin1String("1");
    return r;
}

} // namespace

OpenGazeRecord parseOpenGazeRecord(const QByteArray& line) {
    if (line.size() > MaxOpenGazeLineBytes)
        return malformed(QStringLiteral("a line of %1 bytes is no record: %2").arg(line.size()).arg(quoted(line)));
    QXmlStreamReader xml(line);
    while (!xml.atEnd() && xml.readNext() != QXmlStreamReader::StartElement) {
    }
    if (xml.tokenType() != QXmlStreamReader::StartElement)
        return malformed(QStringLiteral("not an XML element (%1): %2").arg(xml.errorString(), quoted(line)));
    const QStringView name = xml.name();
    if (name == QLatin1String("REC"))
        return gazeRecord(xml.attributes(), line);
    OpenGazeRecord r;
    if (name == QLatin1String("ACK")) {
        r.kind = OpenGazeRecord::Kind::Ack;
    } else if (name == QLatin1String("NACK")) {
        r.kind = OpenGazeRecord::Kind::Nack;
        r.why = QStringLiteral("the tracker refused a command: %1").arg(quoted(line));
    }
    return r;
}

QList<OpenGazeLineReader::Line> OpenGazeLineReader::feed(QByteArrayView bytes) {
    QList<Line> lines;
    for (qsizetype end; (end = bytes.indexOf('\n')) >= 0; bytes = bytes.sliced(end + 1)) {
        appendPending(bytes.first(end), &lines);
        endLine(&lines);
    }
    appendPending(bytes, &lines);
    return lines;
}

void OpenGazeLineReader::clear() {
    m_pending.clear();
    m_dropping = false;
}

// The "+ 1" keeps a full-length line's "\r" while its "\n" is still on the
// way: the verdict must not depend on where the reads split the stream.
void OpenGazeLineReader::appendPending(QByteArrayView bytes, QList<Line>* lines) {
    if (m_dropping)
        return;
    if (m_pending.size() + bytes.size() > m_maxLine + 1) {
        m_pending.clear();
        m_dropping = true;
        lines->append(Line{{}, true});
        return;
    }
    m_pending += bytes;
}

void OpenGazeLineReader::endLine(QList<Line>* lines) {
    if (m_dropping) {
        m_dropping = false; // reported when the drop began
        return;
    }
    QByteArray line;
    line.swap(m_pending);
    if (line.endsWith('\r'))
        line.chop(1);
    if (line.size() > m_maxLine)
        lines->append(Line{{}, true});
    else
        lines->append(Line{std::move(line), false});
}

} // namespace fovea
