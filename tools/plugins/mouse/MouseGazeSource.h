#pragma once

#include "GazeSource.h"

#include <QTimer>

namespace fovea {

// The pointer as gaze: QCursor::pos() in fractions of the primary screen,
// sampled at 60 Hz. A pointer outside the primary screen is an invalid
// sample. Needs a GUI application with a screen.
class MouseGazeSource : public GazeSource {
    Q_OBJECT
  public:
    explicit MouseGazeSource(QObject* parent = nullptr);

  protected:
    bool openSource() override;
    void closeSource() override;

  private:
    void sample();

    QTimer m_timer;
};

} // namespace fovea
