#include "ReplayCsv.h"

#include <algorithm>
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

// A field as an error message quotes it: short, whatever the file holds.
QString shown(const QString& field) {
    constexpr qsizetype Shown = 40;
    return QLatin1Char('\'') + field.left(Shown) +
           (field.size() > Shown ? QStringLiteral("…'") : QStringLiteral("'"));
}

QStringList fieldsOf(QByteArrayView line) {
    QStringList fields = QString::fromUtf8(line).split(QLatin1Char(','));
    for (QString& f : fields)
        f = f.trimmed();
    return fields;
}

struct Row {
    enum class Kind { Sample, Malformed, TimeSkipped };
    Kind kind = Kind::Malformed;
    GazeSample sample;
    QString why; // for Malformed
};

Row malformed(QString why) { return {Row::Kind::Malformed, {}, std::move(why)}; }

// One data row. Equal times are kept: GazeRecorder writes them (a burst,
// a restarted source), and the smoother takes them as no time passed.
Row parseRow(const QStringList& f, double lastT) {
    if (f.size() != 4)
        return malformed(QStringLiteral("expected 4 fields (t,x,y,valid), got %1").arg(f.size()));
    bool ok = false;
    const double t = f[0].toDouble(&ok);
    if (!ok)
        return malformed(QStringLiteral("t is not a number: %1").arg(shown(f[0])));
    if (!std::isfinite(t) || t < lastT)
        return {Row::Kind::TimeSkipped, {}, {}};
    const auto valid = flag(f[3]);
    if (!valid)
        return malformed(QStringLiteral("valid must be 1, 0, true or false: %1").arg(shown(f[3])));
    const auto x = number(f[1]);
    const auto y = number(f[2]);
    // An invalid sample's position does not matter and may be left empty.
    if (*valid && (!x || !y))
        return malformed(QStringLiteral("x and y must be numbers: %1, %2").arg(shown(f[1]), shown(f[2])));
    return {Row::Kind::Sample, GazeSample{t, x.value_or(0.5), y.value_or(0.5), *valid}, {}};
}

QByteArrayView chopLineEnd(QByteArrayView line) {
    while (line.endsWith('\n') || line.endsWith('\r'))
        line.chop(1);
    return line;
}

// Reads a device line by line into one fixed buffer, so that a line
// without an end costs no memory, and stops after maxTotalBytes, so that
// the size cap also holds where the size is not known up front (a pipe).
class LineReader {
  public:
    enum class Result { Line, TooLong, End };

    LineReader(QIODevice& device, qsizetype maxLineBytes, qint64 maxTotalBytes)
        : m_device(device), m_maxLine(maxLineBytes), m_maxTotal(maxTotalBytes),
          // Room for a full line, "\r\n" and readLine's terminating '\0'.
          m_buffer(maxLineBytes + 3, Qt::Uninitialized) {}

    // The next line without its end. TooLong leaves the rest of the line
    // unread until skipRestOfLine().
    Result next(QByteArrayView* line) {
        const qint64 n = readChunk();
        if (n <= 0)
            return Result::End;
        const QByteArrayView chunk(m_buffer.constData(), n);
        m_midLine = !chunk.endsWith('\n') && !m_device.atEnd();
        *line = chopLineEnd(chunk);
        return m_midLine || line->size() > m_maxLine ? Result::TooLong : Result::Line;
    }

    void skipRestOfLine() {
        for (qint64 n = 0; m_midLine && (n = readChunk()) > 0;)
            m_midLine = m_buffer.at(n - 1) != '\n';
        m_midLine = false;
    }

    bool overTotal() const { return m_consumed > m_maxTotal; }

  private:
    qint64 readChunk() {
        if (overTotal())
            return 0;
        const qint64 n = m_device.readLine(m_buffer.data(), m_buffer.size());
        m_consumed += std::max<qint64>(n, 0);
        return n;
    }

    QIODevice& m_device;
    qsizetype m_maxLine;
    qint64 m_maxTotal;
    QByteArray m_buffer;
    qint64 m_consumed = 0;
    bool m_midLine = false;
};

QString tooBig(qint64 limit) {
    return QStringLiteral("the file is larger than the %1 bytes a recording may have").arg(limit);
}

class Parser {
  public:
    Parser(QIODevice& device, const ReplayCsvLimits& limits)
        : m_limits(limits), m_lines(device, limits.maxLineBytes, limits.maxFileBytes) {}

    ReplayCsv run() {
        if (readHeader())
            readRows();
        if (!m_csv.fatal.isEmpty())
            m_csv.samples.clear();
        return std::move(m_csv);
    }

  private:
    bool readHeader() {
        QByteArrayView header;
        const LineReader::Result r = m_lines.next(&header);
        if (r == LineReader::Result::Line && fieldsOf(header.trimmed()) == QStringList{"t", "x", "y", "valid"})
            return true;
        // A header that long is no header: nothing more is read.
        m_csv.fatal = QStringLiteral("line 1: expected the header 't,x,y,valid', got '%1'")
                          .arg(QString::fromUtf8(header.trimmed()).left(80));
        return false;
    }

    void readRows() {
        QByteArrayView line;
        for (qint64 number = 2;; ++number) {
            const LineReader::Result r = m_lines.next(&line);
            if (r == LineReader::Result::End)
                break;
            if (r == LineReader::Result::TooLong) {
                m_lines.skipRestOfLine();
                addError(number, QStringLiteral("longer than %1 bytes").arg(m_limits.maxLineBytes));
                continue;
            }
            if (!line.trimmed().isEmpty() && !addRow(number, line))
                return;
        }
        if (m_lines.overTotal())
            m_csv.fatal = tooBig(m_limits.maxFileBytes);
    }

    // False when the sample cap is reached.
    bool addRow(qint64 number, QByteArrayView line) {
        const Row row = parseRow(fieldsOf(line), m_lastT);
        switch (row.kind) {
        case Row::Kind::Malformed:
            addError(number, row.why);
            return true;
        case Row::Kind::TimeSkipped:
            ++m_csv.timeSkippedRows;
            return true;
        case Row::Kind::Sample:
            break;
        }
        if (m_csv.samples.size() >= m_limits.maxSamples) {
            m_csv.fatal = QStringLiteral("line %1: more than %2 samples; split the recording")
                              .arg(number)
                              .arg(m_limits.maxSamples);
            return false;
        }
        m_lastT = row.sample.t;
        m_csv.samples << row.sample;
        return true;
    }

    void addError(qint64 number, const QString& why) {
        if (m_csv.errors.size() < m_limits.maxErrors)
            m_csv.errors << QStringLiteral("line %1: %2").arg(number).arg(why);
        ++m_csv.malformedRows;
    }

    const ReplayCsvLimits& m_limits;
    LineReader m_lines;
    ReplayCsv m_csv;
    double m_lastT = -INFINITY;
};

} // namespace

ReplayCsv parseReplayCsv(QIODevice& device, const ReplayCsvLimits& limits) {
    // Refused before a byte is read where the size is known (a file).
    if (!device.isSequential() && device.size() - device.pos() > limits.maxFileBytes) {
        ReplayCsv csv;
        csv.fatal = tooBig(limits.maxFileBytes);
        return csv;
    }
    return Parser(device, limits).run();
}

} // namespace fovea
