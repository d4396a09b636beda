#include "ReplayGazeSource.h"

#include "ReplayCsv.h"

#include <QFile>

#include <algorithm>
#include <cmath>

namespace fovea {
namespace {

// Enough to find a broken export, not so many that they bury the output.
constexpr qsizetype MaxReportedErrors = 20;

} // namespace

ReplayGazeSource::ReplayGazeSource(QString path, QObject* parent)
    : GazeSource(parent), m_path(std::move(path)) {
    m_timer.setSingleShot(true);
    m_timer.setTimerType(Qt::PreciseTimer);
    connect(&m_timer, &QTimer::timeout, this, &ReplayGazeSource::deliverDue);
}

bool ReplayGazeSource::openSource() {
    QFile file(m_path);
    if (!file.open(QIODevice::ReadOnly))
        return fail(QStringLiteral("cannot read %1: %2").arg(m_path, file.errorString()));
    const ReplayCsv csv = parseReplayCsv(file);
    if (!csv.fatal.isEmpty())
        return fail(QStringLiteral("%1: %2").arg(m_path, csv.fatal));
    if (csv.samples.isEmpty())
        return fail(QStringLiteral("%1: no samples (%2 malformed rows)").arg(m_path).arg(csv.errors.size()));
    m_samples = csv.samples;
    const double t0 = m_samples.first().t;
    for (GazeSample& s : m_samples)
        s.t -= t0;
    m_next = 0;
    setState(State::Connected);
    for (qsizetype i = 0; i < csv.errors.size() && i < MaxReportedErrors; ++i)
        reportError(QStringLiteral("%1: %2").arg(m_path, csv.errors[i]));
    if (csv.errors.size() > MaxReportedErrors)
        reportError(QStringLiteral("%1: %2 more malformed rows")
                        .arg(m_path)
                        .arg(csv.errors.size() - MaxReportedErrors));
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
