// parseReplayCsv and the smoother behind it on arbitrary bytes: the parse
// returns, stays within its limits and gives only finite, ordered samples,
// and the smoothed points are finite and on the screen.
#include "GazeSmoother.h"
#include "FuzzRequire.h"
#include "ReplayCsv.h"

#include <QBuffer>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

using namespace fovea;
using fuzz::require;

namespace {

void checkParse(const ReplayCsv& csv, const ReplayCsvLimits& limits) {
    require(csv.errors.size() <= limits.maxErrors);
    require(csv.malformedRows >= csv.errors.size());
    require(csv.samples.size() <= limits.maxSamples);
    require(csv.fatal.isEmpty() || csv.samples.isEmpty());
    for (const QString& e : csv.errors)
        require(e.size() < 400);
    double lastT = -INFINITY;
    for (const GazeSample& s : csv.samples) {
        require(std::isfinite(s.t) && s.t >= lastT);
        require(std::isfinite(s.x) && std::isfinite(s.y));
        lastT = s.t;
    }
}

void checkSmoothed(const QList<GazeSample>& samples, GazeSmoother::Settings settings) {
    GazeSmoother smoother(settings);
    double lastT = -INFINITY;
    for (const GazeSample& raw : samples) {
        const GazeSample out = smoother.push(raw);
        require(std::isfinite(out.t) && out.t >= lastT);
        require(out.x >= 0.0 && out.x <= 1.0); // false for NaN too
        require(out.y >= 0.0 && out.y <= 1.0);
        lastT = out.t;
    }
}

ReplayCsv parse(const QByteArray& bytes, const ReplayCsvLimits& limits) {
    QBuffer buffer;
    buffer.setData(bytes);
    buffer.open(QIODevice::ReadOnly);
    return parseReplayCsv(buffer, limits);
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const QByteArray bytes(reinterpret_cast<const char*>(data), qsizetype(size));
    const ReplayCsvLimits defaults;
    const ReplayCsv csv = parse(bytes, defaults);
    checkParse(csv, defaults);
    checkSmoothed(csv.samples, {});
    checkSmoothed(csv.samples, {1e-3, 1e3, 1e3}); // a filter that swings hard
    // Tight limits, so that inputs as small as a fuzzer's reach every cap.
    ReplayCsvLimits tight;
    tight.maxFileBytes = 2048;
    tight.maxSamples = 16;
    tight.maxLineBytes = 48;
    tight.maxErrors = 3;
    checkParse(parse(bytes, tight), tight);
    return 0;
}
