#include "ReplayGazeSource.h"

#include "ReplayCsv.h"

#include <QFile>
#include <QFileInfo>

#include <algorithm>
#include <cmath>

namespace fovea {
namespace {

// What the parser skipped, at most ReplayCsvLimits::maxErrors lines and
// two summaries, however broken the file.
QStringList problemsOf(const ReplayCsv& csv) {
    QStringList problems = csv.errors;
    if (csv.malformedRows > csv.errors.size())
        problems << QStringLiteral("%1 more malformed rows").arg(csv.malformedRows - csv.errors.size());
    if (csv.timeSkippedRows > 0)
        problems << QStringLiteral("%1 rows skipped: time not finite or going back").arg(csv.timeSkippedRows);
    return problems;
}

// Times count from the first row. Rows so far from it that the difference
// overflows would never come due: they end the recording instead.
QList<GazeSample> fromFirstRow(QList<GazeSample> samples) {
    const double t0 = samples.isEmpty() ? 0.0 : samples.first().t;
    for (qsizetype i = 0; i < samples.size(); ++i) {
        samples[i].t -= t0;
        if (!std::isfinite(samples[i].t)) {
            samples.resize(i);
            break;
        }
    }
    return samples;
}

} // namespace

ReplayGazeSource::ReplayGazeSource(QString path, QObject* parent)
    : GazeSource(parent), m_path(std::move(path)) {
    m_timer.setSingleShot(true);
    m_timer.setTimerType(Qt::PreciseTimer);
    connect(&m_timer, &QTimer::timeout, this, &ReplayGazeSource::deliverDue);
}

bool ReplayGazeSource::openSource() {
    // A FIFO or a device would block the open and the read for ever.
    if (!QFileInfo(m_path).isFile())
        return fail(QStringLiteral("cannot read %1: not a regular file").arg(m_path));
    QFile file(m_path);
    if (!file.open(QIODevice::ReadOnly))
        return fail(QStringLiteral("cannot read %1: %2").arg(m_path, file.errorString()));
    const ReplayCsv csv = parseReplayCsv(file);
    if (!csv.fatal.isEmpty())
        return fail(QStringLiteral("%1: %2").arg(m_path, csv.fatal));
    if (csv.samples.isEmpty())
        return fail(QStringLiteral("%1: no samples (%2 malformed rows, %3 with a bad time)")
                        .arg(m_path)
                        .arg(csv.malformedRows)
                        .arg(csv.timeSkippedRows));
    m_samples = fromFirstRow(csv.samples);
    m_next = 0;
    setState(State::Connected);
    for (const QString& problem : problemsOf(csv))
        reportError(QStringLiteral("%1: %2").arg(m_path, problem));
    scheduleNext();
    return true;
}

void ReplayGazeSource::closeSource() {
    m_timer.stop();
    m_samples.clear();
    m_next = 0;
}

void ReplayGazeSource::deliverDue() {
    const double now = elapsedSeconds();
    while (m_next < m_samples.size() && m_samples[m_next].t <= now) {
        emit sampleReady(m_samples[m_next++]);
        if (state() != State::Connected)
            return; // a receiver closed us
    }
    scheduleNext();
}

void ReplayGazeSource::scheduleNext() {
    if (m_next >= m_samples.size()) {
        setState(State::Finished);
        return;
    }
    // Long gaps wake up hourly and look again: deliverDue sends only what is due.
    const double waitMs = std::clamp((m_samples[m_next].t - elapsedSeconds()) * 1000.0, 0.0, 3.6e6);
    m_timer.start(int(std::ceil(waitMs)));
}

} // namespace fovea
