// The Open Gaze line reader and record parser on arbitrary bytes: the
// reader holds no more than its limit and finds the same lines however the
// stream is split into reads; every record parses to a kind, and a gaze
// record has finite coordinates.
#include "OpenGazeRecord.h"
#include "FuzzRequire.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

using namespace fovea;
using fuzz::require;

namespace {

// Small enough that a fuzzer's inputs reach it.
constexpr qsizetype TightLineBytes = 96;

QList<OpenGazeLineReader::Line> readAll(QByteArrayView stream, qsizetype maxLineBytes, qsizetype step) {
    OpenGazeLineReader reader(maxLineBytes);
    QList<OpenGazeLineReader::Line> lines;
    for (qsizetype at = 0; at < stream.size(); at += step) {
        lines += reader.feed(stream.sliced(at, std::min(step, stream.size() - at)));
        require(reader.pendingBytes() <= maxLineBytes + 1);
    }
    return lines;
}

bool sameLines(const QList<OpenGazeLineReader::Line>& a, const QList<OpenGazeLineReader::Line>& b) {
    if (a.size() != b.size())
        return false;
    for (qsizetype i = 0; i < a.size(); ++i)
        if (a[i].tooLong != b[i].tooLong || a[i].bytes != b[i].bytes)
            return false;
    return true;
}

void checkRecord(const QByteArray& line) {
    const OpenGazeRecord r = parseOpenGazeRecord(line);
    switch (r.kind) {
    case OpenGazeRecord::Kind::Gaze:
        require(std::isfinite(r.x) && std::isfinite(r.y));
        break;
    case OpenGazeRecord::Kind::Malformed:
    case OpenGazeRecord::Kind::Nack:
        require(!r.why.isEmpty() && r.why.size() < 1024);
        break;
    case OpenGazeRecord::Kind::Ack:
    case OpenGazeRecord::Kind::Ignored:
        break;
    default:
        std::abort();
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const QByteArrayView stream(reinterpret_cast<const char*>(data), qsizetype(size));
    const qsizetype whole = std::max<qsizetype>(stream.size(), 1);
    for (const qsizetype limit : {MaxOpenGazeLineBytes, TightLineBytes}) {
        const QList<OpenGazeLineReader::Line> lines = readAll(stream, limit, whole);
        for (const qsizetype step : {qsizetype(1), qsizetype(7), limit})
            require(sameLines(readAll(stream, limit, step), lines));
        for (const OpenGazeLineReader::Line& line : lines) {
            require(line.tooLong ? line.bytes.isEmpty() : line.bytes.size() <= limit);
            if (!line.tooLong)
                checkRecord(line.bytes);
        }
    }
    // The parser alone, on the raw bytes as one line.
    checkRecord(QByteArray(stream.data(), stream.size()));
    return 0;
}
