#pragma once

#include <QByteArray>
#include <QByteArrayView>
#include <QList>
#include <QString>

namespace fovea {

// A real record with every field enabled is about a kilobyte; a longer
// line is no Open Gaze record.
inline constexpr qsizetype MaxOpenGazeLineBytes = 64 * 1024;

// One line of Gazepoint's Open Gaze API (XML, one element per line):
// a <REC …/> with the fixation point of gaze FPOGX, FPOGY (screen
// fractions, top-left origin) and FPOGV (1 = valid), an <ACK …/> or a
// <NACK …/> to a command, or anything else, which is ignored.
struct OpenGazeRecord {
    enum class Kind { Gaze, Ack, Nack, Ignored, Malformed };
    Kind kind = Kind::Ignored;
    double x = 0.5, y = 0.5;
    bool valid = false;
    QString why; // for Malformed and Nack
};

// A line longer than MaxOpenGazeLineBytes is Malformed, unread.
OpenGazeRecord parseOpenGazeRecord(const QByteArray& line);

// Cuts the tracker's byte stream into lines (ended by "\n", a "\r" before
// it dropped), however it is split into reads. A line that grows past
// maxLineBytes is dropped, up to its end, as it comes: a peer that never
// ends a line costs no more than that.
class OpenGazeLineReader {
  public:
    struct Line {
        QByteArray bytes;
        bool tooLong = false; // dropped: bytes is empty
    };

    explicit OpenGazeLineReader(qsizetype maxLineBytes = MaxOpenGazeLineBytes) : m_maxLine(maxLineBytes) {}

    // The lines that bytes completes, in order; each over-long line once.
    QList<Line> feed(QByteArrayView bytes);
    void clear();
    // Bytes held for the line not yet ended: at most maxLineBytes + 1.
    qsizetype pendingBytes() const { return m_pending.size(); }

  private:
    void appendPending(QByteArrayView bytes, QList<Line>* lines);
    void endLine(QList<Line>* lines);

    qsizetype m_maxLine;
    QByteArray m_pending;
    bool m_dropping = false; // inside an over-long line, already reported
};

} // namespace fovea
