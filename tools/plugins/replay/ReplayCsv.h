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
//
// The file may come from anywhere, so every cost is bounded: what the
// parser holds is at most one line and the samples, whatever the bytes.
struct ReplayCsvLimits {
    qint64 maxFileBytes = qint64(256) << 20;
    // 4 M samples are over an hour at 1000 Hz, and 128 MiB in memory.
    qsizetype maxSamples = 4'000'000;
    // A row is ~30 bytes; a longer line is one error, not a buffer.
    qsizetype maxLineBytes = 4096;
    // Enough to find a broken export, not so many that they bury the output.
    qsizetype maxErrors = 20;
};

struct ReplayCsv {
    QList<GazeSample> samples;   // t as in the file: finite, never decreasing
    QStringList errors;          // "line N: why" for the first maxErrors malformed rows
    qsizetype malformedRows = 0; // every malformed row, listed in errors or not
    // Rows skipped because t is not finite or goes back in time (after the
    // last accepted row): one count, as one bad clock makes thousands.
    qsizetype timeSkippedRows = 0;
    QString fatal; // set when nothing could be read; samples is then empty
};

ReplayCsv parseReplayCsv(QIODevice& device, const ReplayCsvLimits& limits = {});

} // namespace fovea
