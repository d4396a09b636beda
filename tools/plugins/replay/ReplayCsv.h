#pragma once

#include "GazeSample.h"

#include <QIODevice>
#include <QList>
#include <QString>
#include <QStringList>

namespace fovea {

// A gaze recording: a CSV with the header `t,x,y,valid` (t in seconds, x
// and y in screen fractions, valid 1/0 or true/false). Rows that do not
// parse are reported with their line number and skipped; a missing or
// wrong header makes the whole file unreadable.
struct ReplayCsv {
    QList<GazeSample> samples; // t as in the file
    QStringList errors;        // "line N: why", one per skipped row
    QString fatal;             // set when nothing could be read
};

ReplayCsv parseReplayCsv(QIODevice& device);

} // namespace fovea
