#pragma once

#include "GazeRecorder.h"
#include "GazeSession.h"

#include <QDockWidget>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QFormLayout;
class QLabel;
class QLineEdit;
class QPushButton;
class QSpinBox;

namespace fovea {

// The eye tracker (DESIGN.md, "Inspection tools"): which gaze plugin and
// where it reads from, connect/disconnect, the 1€ filter, the ROI
// governor's target frame rate, and recording raw gaze to a CSV that the
// replay plugin plays back. Owns the GazeSession.
// Setters never emit; the signals report what the user changed, and
// gazePoint every smoothed point.
class EyeTrackerDock : public QDockWidget {
    Q_OBJECT
  public:
    static constexpr quint16 DefaultOpenGazePort = 4242;
    static constexpr double DefaultTargetFps = 30;

    explicit EyeTrackerDock(QWidget* parent = nullptr);
    ~EyeTrackerDock() override;

    // The SOURCE string the controls describe: "mouse", "replay:FILE" or
    // "opengaze://HOST:PORT".
    QString sourceString() const;
    // Shows SOURCE in the controls (scheme, host, port or file); does not connect.
    void setSourceString(const QString& source);
    // Opens SOURCE, after closing any open one. False, with the reason in
    // the error label, when it cannot be opened at all.
    bool connectSource(const QString& source);
    void disconnectSource();
    // Whether a source is open and not finished.
    bool isActive() const;

    GazeSmoother::Settings smoothing() const;
    void setSmoothing(GazeSmoother::Settings settings);

    bool governorEnabled() const;
    double targetFps() const;
    void setGovernor(bool enabled, double targetFps);

    // Where the record button writes; empty (the default) asks with a dialog.
    void setRecordPath(const QString& path);
    bool startRecording(const QString& path);
    void stopRecording();
    bool isRecording() const { return m_recorder.isRecording(); }

    GazeSession& session() { return m_session; }

  signals:
    // A smoothed point in screen fractions (0..1, top-left origin); an
    // invalid one repeats the held point.
    void gazePoint(double x, double y, bool valid);
    void connectionStateChanged(fovea::GazeSource::State state);
    void governorChanged(bool enabled, double targetFps);
    void smoothingChanged(fovea::GazeSmoother::Settings settings);

  private:
    void buildSourceRows(QWidget* body, QFormLayout* form);
    void buildFilterRows(QWidget* body, QFormLayout* form);
    void buildGovernorAndRecordRows(QWidget* body, QFormLayout* form);
    void connectControls();
    void fillSchemes();
    QString scheme() const;
    void showSchemeRows();
    void onConnectClicked();
    void onRecordClicked();
    void browseReplayFile();
    void onPoint(const GazeSample& smoothed);
    void onStateChanged(GazeSource::State state);
    void showState(GazeSource::State state);
    void showError(const QString& message);
    void onSmoothingEdited();
    void emitGovernor();

    GazeSession m_session;
    GazeRecorder m_recorder;
    QString m_recordPath;
    QString m_activeSource; // what the state label names
    QFormLayout* m_form = nullptr;
    QComboBox* m_scheme = nullptr;
    QLineEdit* m_host = nullptr;
    QSpinBox* m_port = nullptr;
    QWidget* m_replayRow = nullptr;
    QLineEdit* m_replayFile = nullptr;
    QPushButton* m_browse = nullptr;
    QPushButton* m_connect = nullptr;
    QLabel* m_state = nullptr;
    QLabel* m_error = nullptr;
    QDoubleSpinBox* m_minCutoff = nullptr;
    QDoubleSpinBox* m_beta = nullptr;
    QDoubleSpinBox* m_derivativeCutoff = nullptr;
    QCheckBox* m_governor = nullptr;
    QDoubleSpinBox* m_targetFps = nullptr;
    QPushButton* m_record = nullptr;
    QStringList m_recentErrors;
};

} // namespace fovea
