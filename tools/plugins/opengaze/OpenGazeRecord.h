#pragma once

#include <QByteArray>
#include <QString>

namespace fovea {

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

OpenGazeRecord parseOpenGazeRecord(const QByteArray& line);

} // namespace fovea
