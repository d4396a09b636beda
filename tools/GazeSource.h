#pragma once

#include "GazeSample.h"

#include <QElapsedTimer>
#include <QObject>
#include <QString>

namespace fovea {

// A gaze source: delivers timestamped gaze points, reports whether it is
// connected and what went wrong. Plugins implement openSource/closeSource;
// callers use open/close and the signals.
//
// This class lives in a shared library (fovea_gazeapi) that the program
// and every plugin link, so all of them see one meta-object: signals,
// connections and qobject_cast work across the plugin boundary.
class GazeSource : public QObject {
    Q_OBJECT
  public:
    enum class State {
        Closed,       // not opened, or closed
        Connecting,   // opened, waiting for the first connection
        Connected,    // samples flow
        Reconnecting, // was connected, lost it, trying again
        Finished,     // no more samples will come (a replay reached its end)
    };
    Q_ENUM(State)

    explicit GazeSource(QObject* parent = nullptr);
    ~GazeSource() override;

    // Starts the source and its clock. Returns false, with errorString()
    // saying why, when the source cannot be opened at all; a source that
    // connects asynchronously returns true and reports through stateChanged.
    bool open();
    void close();

    State state() const { return m_state; }
    // The last error, from open() or reported later.
    QString errorString() const { return m_error; }

  signals:
    void sampleReady(const fovea::GazeSample& sample);
    void stateChanged(fovea::GazeSource::State state);
    void errorOccurred(const QString& message);

  protected:
    virtual bool openSource() = 0;
    virtual void closeSource() = 0;

    void setState(State state);
    // Records a failure of open(); returns false for `return fail(...)`.
    bool fail(const QString& message);
    // Reports an error while running (the source goes on).
    void reportError(const QString& message);
    // Seconds since open(), on a monotonic clock.
    double elapsedSeconds() const;

  private:
    State m_state = State::Closed;
    QString m_error;
    QElapsedTimer m_clock;
};

// The root object of a gaze plugin. Each plugin's JSON metadata lists the
// SOURCE schemes it serves ({"schemes": ["replay"]}), so the loader picks a
// plugin without loading the others.
class GazeSourceFactory {
  public:
    virtual ~GazeSourceFactory() = default;
    // Creates a closed source for SOURCE (the whole string, e.g.
    // "replay:walk.csv"); nullptr, with *error set, when the string is
    // malformed for this scheme.
    virtual GazeSource* create(const QString& source, QObject* parent, QString* error) = 0;
};

} // namespace fovea

#define FOVEA_GAZE_SOURCE_IID "org.fovea.GazeSource/1.0"
Q_DECLARE_INTERFACE(fovea::GazeSourceFactory, FOVEA_GAZE_SOURCE_IID)
