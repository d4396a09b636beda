#pragma once

#include "GazeSource.h"

#include <QList>
#include <QTimer>

namespace fovea {

// Plays a recorded CSV (see ReplayCsv.h) on its own time stamps: the first
// row comes at open(), each later one t − t_first seconds after it, and
// that is the sample's t. A late timer delivers the overdue rows at once,
// in order, so the sequence never depends on the machine's load. At the
// end the state becomes Finished.
class ReplayGazeSource : public GazeSource {
    Q_OBJECT
  public:
    explicit ReplayGazeSource(QString path, QObject* parent = nullptr);

    QString path() const { return m_path; }

  protected:
    bool openSource() override;
    void closeSource() override;

  private:
    void deliverDue();
    void scheduleNext();

    QString m_path;
    QList<GazeSample> m_samples;
    qsizetype m_next = 0;
    QTimer m_timer;
};

} // namespace fovea
