#include "GazeRecorder.h"

#include <algorithm>

namespace fovea {

bool GazeRecorder::start(const QString& path) {
    stop();
    m_error.clear();
    m_file.setFileName(path);
    if (!m_file.open(QIODevice::WriteOnly | QIODevice::Truncate | QIODevice::Text)) {
        m_error = QStringLiteral("cannot write %1: %2").arg(path, m_file.errorString());
        return false;
    }
    m_file.write("t,x,y,valid\n");
    // The file starts at t = 0 whatever the source's clock says.
    m_lastT = 0;
    m_restarted = true;
    m_written = 0;
    return true;
}

void GazeRecorder::stop() {
    if (m_file.isOpen())
        m_file.close();
}

void GazeRecorder::sourceRestarted() { m_restarted = true; }

void GazeRecorder::write(const GazeSample& sample) {
    if (!m_file.isOpen())
        return;
    if (m_restarted) {
        m_offset = m_lastT - sample.t;
        m_restarted = false;
    }
    // The replay plugin refuses rows that go back in time.
    const double t = std::max(sample.t + m_offset, m_lastT);
    m_lastT = t;
    const QString row = QStringLiteral("%1,%2,%3,%4\n")
                            .arg(QString::number(t, 'f', 6), QString::number(sample.x, 'f', 6),
                                 QString::number(sample.y, 'f', 6), sample.valid ? QStringLiteral("1")
                                                                                : QStringLiteral("0"));
    m_file.write(row.toUtf8());
    ++m_written;
}

} // namespace fovea
