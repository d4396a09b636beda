#pragma once

#include "GazePluginLoader.h"
#include "GazeSmoother.h"
#include "GazeSource.h"

#include <QObject>
#include <QPointer>

namespace fovea {

// What a view or a dock needs from an eye tracker: open a SOURCE string,
// get smoothed points. Owns the source (from its plugin) and the smoother.
class GazeSession : public QObject {
    Q_OBJECT
  public:
    explicit GazeSession(QObject* parent = nullptr);
    ~GazeSession() override;

    // Creates and opens the source for SOURCE (see GazePluginLoader), after
    // stopping any previous one. False, with errorString() saying why, when
    // it cannot be opened at all.
    bool start(const QString& source);
    void stop();

    GazeSource* source() const { return m_source; }
    GazeSource::State state() const;
    // Whether the source has been connected at least once since start().
    bool hasConnected() const { return m_hasConnected; }
    QString errorString() const { return m_error; }

    GazeSmoother::Settings smoothing() const { return m_smoother.settings(); }
    void setSmoothing(GazeSmoother::Settings settings) { m_smoother.setSettings(settings); }
    // The last smoothed point (the screen centre, invalid, before any).
    GazeSample lastPoint() const { return m_last; }
    GazePluginLoader& loader() { return m_loader; }

  signals:
    void pointReady(const fovea::GazeSample& smoothed);
    void stateChanged(fovea::GazeSource::State state);
    void errorOccurred(const QString& message);

  private:
    void onSample(const GazeSample& raw);
    void onStateChanged(GazeSource::State state);
    void onError(const QString& message);

    GazePluginLoader m_loader;
    GazeSmoother m_smoother;
    QPointer<GazeSource> m_source;
    GazeSample m_last;
    bool m_hasConnected = false;
    QString m_error;
};

} // namespace fovea
