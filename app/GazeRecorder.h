#pragma once

#include "GazeSample.h"

#include <QFile>
#include <QString>

namespace fovea {

// Writes raw gaze samples as the replay plugin reads them: a CSV with the
// header t,x,y,valid. Sources restart their clock at each connect, so
// times are shifted to keep the file in order across sources.
class GazeRecorder {
  public:
    // False, with errorString() saying why, when PATH cannot be written.
    bool start(const QString& path);
    void stop();
    bool isRecording() const { return m_file.isOpen(); }
    QString path() const { return m_file.fileName(); }
    QString errorString() const { return m_error; }
    qsizetype samplesWritten() const { return m_written; }

    // A new source starts its clock at 0: continue after the last time written.
    void sourceRestarted();
    void write(const GazeSample& sample);

  private:
    QFile m_file;
    QString m_error;
    double m_offset = 0;
    double m_lastT = 0;
    bool m_restarted = false;
    qsizetype m_written = 0;
};

} // namespace fovea
