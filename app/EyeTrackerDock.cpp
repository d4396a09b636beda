#include "EyeTrackerDock.h"

#include "WidgetNames.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QUrl>

namespace fovea {
namespace {

const QString Mouse = QStringLiteral("mouse");
const QString Replay = QStringLiteral("replay");
const QString OpenGaze = QStringLiteral("opengaze");
// The last errors, in the error label's tooltip: the label shows only the latest.
constexpr qsizetype RecentErrorCount = 5;

QDoubleSpinBox* cutoffSpinBox(QWidget* parent, const QString& name, double value) {
    auto* box = named(new QDoubleSpinBox(parent), name);
    box->setRange(0.01, 60);
    box->setDecimals(2);
    box->setSingleStep(0.1);
    box->setSuffix(QStringLiteral(" Hz"));
    box->setValue(value);
    return box;
}

QString schemeTitle(const QString& scheme) {
    if (scheme == Mouse)
        return QObject::tr("Mouse pointer");
    if (scheme == Replay)
        return QObject::tr("Replay a recording");
    if (scheme == OpenGaze)
        return QObject::tr("Open Gaze (Gazepoint)");
    return scheme; // a plugin this dock does not know yet
}

// An IPv6 address needs brackets inside a URL.
QString hostForUrl(const QString& host) {
    return host.contains(QLatin1Char(':')) && !host.startsWith(QLatin1Char('[')) ? QStringLiteral("[%1]").arg(host)
                                                                                  : host;
}

} // namespace

EyeTrackerDock::EyeTrackerDock(QWidget* parent) : QDockWidget(tr("Eye tracker"), parent) {
    named(this, "eyeTrackerDock");
    auto* body = new QWidget(this);
    m_form = new QFormLayout(body);
    buildSourceRows(body, m_form);
    buildFilterRows(body, m_form);
    buildGovernorAndRecordRows(body, m_form);
    setWidget(body);
    fillSchemes();
    showSchemeRows();
    showState(GazeSource::State::Closed);
    connectControls();
}

EyeTrackerDock::~EyeTrackerDock() {
    // The session's source must not call back into a half-destroyed dock.
    m_session.disconnect(this);
    m_session.stop();
    m_recorder.stop();
}

void EyeTrackerDock::buildSourceRows(QWidget* body, QFormLayout* form) {
    m_scheme = named(new QComboBox(body), "gazeSourceCombo");
    m_host = named(new QLineEdit(QStringLiteral("127.0.0.1"), body), "gazeHostEdit");
    m_port = named(new QSpinBox(body), "gazePortSpinBox");
    m_port->setRange(1, 65535);
    m_port->setValue(DefaultOpenGazePort);
    m_replayRow = new QWidget(body);
    auto* replay = new QHBoxLayout(m_replayRow);
    replay->setContentsMargins(0, 0, 0, 0);
    m_replayFile = named(new QLineEdit(m_replayRow), "gazeReplayFileEdit");
    m_replayFile->setPlaceholderText(tr("A CSV with the header t,x,y,valid"));
    m_browse = named(new QPushButton(tr("Browse…"), m_replayRow), "gazeReplayBrowseButton");
    replay->addWidget(m_replayFile);
    replay->addWidget(m_browse);
    m_connect = named(new QPushButton(tr("Connect"), body), "gazeConnectButton");
    m_state = named(new QLabel(body), "gazeStateLabel");
    m_state->setWordWrap(true);
    m_error = named(new QLabel(body), "gazeErrorLabel");
    m_error->setWordWrap(true);
    // Messages wrap inside the dock rather than widen it (and shift the view).
    for (QLabel* label : {m_state, m_error})
        label->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Minimum);
    m_error->setStyleSheet(QStringLiteral("color: #c62828;"));
    m_error->setVisible(false);
    form->addRow(tr("Source"), m_scheme);
    form->addRow(tr("Host"), m_host);
    form->addRow(tr("Port"), m_port);
    form->addRow(tr("File"), m_replayRow);
    form->addRow(m_connect);
    form->addRow(tr("State"), m_state);
    form->addRow(m_error);
}

void EyeTrackerDock::buildFilterRows(QWidget* body, QFormLayout* form) {
    const GazeSmoother::Settings defaults;
    m_minCutoff = cutoffSpinBox(body, "gazeMinCutoffSpinBox", defaults.minCutoffHz);
    m_minCutoff->setToolTip(tr("1€ filter: lower it for less jitter at rest"));
    m_beta = named(new QDoubleSpinBox(body), "gazeBetaSpinBox");
    m_beta->setRange(0, 10);
    m_beta->setDecimals(4);
    m_beta->setSingleStep(0.001);
    m_beta->setValue(defaults.beta);
    m_beta->setToolTip(tr("1€ filter: raise it for less lag in fast movements"));
    m_derivativeCutoff = cutoffSpinBox(body, "gazeDerivativeCutoffSpinBox", defaults.derivativeCutoffHz);
    m_derivativeCutoff->setToolTip(tr("1€ filter: cutoff of the speed estimate"));
    form->addRow(tr("Min cutoff"), m_minCutoff);
    form->addRow(tr("Beta"), m_beta);
    form->addRow(tr("Derivative cutoff"), m_derivativeCutoff);
}

void EyeTrackerDock::buildGovernorAndRecordRows(QWidget* body, QFormLayout* form) {
    m_governor = named(new QCheckBox(tr("Resize the ROI to hold this frame rate"), body), "governorEnabledCheckBox");
    m_targetFps = named(new QDoubleSpinBox(body), "targetFpsSpinBox");
    m_targetFps->setRange(1, 240);
    m_targetFps->setDecimals(0);
    m_targetFps->setSuffix(tr(" fps"));
    m_targetFps->setValue(DefaultTargetFps);
    m_record = named(new QPushButton(tr("Record…"), body), "gazeRecordButton");
    m_record->setToolTip(tr("Records the raw gaze to a CSV the replay source plays back"));
    form->addRow(tr("Target"), m_targetFps);
    form->addRow(m_governor);
    form->addRow(m_record);
}

void EyeTrackerDock::connectControls() {
    connect(m_scheme, &QComboBox::currentIndexChanged, this, &EyeTrackerDock::showSchemeRows);
    connect(m_browse, &QPushButton::clicked, this, &EyeTrackerDock::browseReplayFile);
    connect(m_connect, &QPushButton::clicked, this, &EyeTrackerDock::onConnectClicked);
    connect(m_record, &QPushButton::clicked, this, &EyeTrackerDock::onRecordClicked);
    for (QDoubleSpinBox* box : {m_minCutoff, m_beta, m_derivativeCutoff})
        connect(box, &QDoubleSpinBox::valueChanged, this, &EyeTrackerDock::onSmoothingEdited);
    connect(m_governor, &QCheckBox::toggled, this, &EyeTrackerDock::emitGovernor);
    connect(m_targetFps, &QDoubleSpinBox::valueChanged, this, &EyeTrackerDock::emitGovernor);
    connect(&m_session, &GazeSession::pointReady, this, &EyeTrackerDock::onPoint);
    connect(&m_session, &GazeSession::stateChanged, this, &EyeTrackerDock::onStateChanged);
    connect(&m_session, &GazeSession::errorOccurred, this, &EyeTrackerDock::showError);
}

void EyeTrackerDock::fillSchemes() {
    const QList<GazePluginLoader::Plugin> plugins = m_session.loader().plugins();
    for (const GazePluginLoader::Plugin& p : plugins)
        for (const QString& s : p.schemes) {
            m_scheme->addItem(schemeTitle(s), s);
            m_scheme->setItemData(m_scheme->count() - 1, p.description, Qt::ToolTipRole);
        }
    if (m_scheme->count() == 0)
        showError(tr("No gaze plugins found (searched %1).").arg(GazePluginLoader::searchPaths().join(", ")));
    const int mouse = m_scheme->findData(Mouse);
    if (mouse >= 0)
        m_scheme->setCurrentIndex(mouse);
}

QString EyeTrackerDock::scheme() const { return m_scheme->currentData().toString(); }

void EyeTrackerDock::showSchemeRows() {
    m_form->setRowVisible(m_host, scheme() == OpenGaze);
    m_form->setRowVisible(m_port, scheme() == OpenGaze);
    m_form->setRowVisible(m_replayRow, scheme() == Replay);
}

QString EyeTrackerDock::sourceString() const {
    const QString s = scheme();
    if (s == Replay)
        return QStringLiteral("replay:%1").arg(m_replayFile->text().trimmed());
    if (s == OpenGaze)
        return QStringLiteral("opengaze://%1:%2").arg(hostForUrl(m_host->text().trimmed())).arg(m_port->value());
    return s;
}

void EyeTrackerDock::setSourceString(const QString& source) {
    const QString s = GazePluginLoader::schemeOf(source);
    const int index = m_scheme->findData(s);
    if (index >= 0)
        m_scheme->setCurrentIndex(index);
    if (s == Replay)
        m_replayFile->setText(source.section(QLatin1Char(':'), 1));
    if (s == OpenGaze) {
        const QUrl url(source.trimmed());
        if (!url.host().isEmpty())
            m_host->setText(url.host());
        m_port->setValue(url.port(DefaultOpenGazePort));
    }
}

bool EyeTrackerDock::connectSource(const QString& source) {
    showError({});
    m_activeSource = source;
    if (m_recorder.isRecording())
        m_recorder.sourceRestarted();
    if (!m_session.start(source)) {
        showError(m_session.errorString());
        showState(GazeSource::State::Closed);
        emit connectionStateChanged(GazeSource::State::Closed);
        return false;
    }
    // Raw samples, not smoothed ones, go to the recording: a replay goes
    // through the filter again.
    connect(m_session.source(), &GazeSource::sampleReady, this,
            [this](const GazeSample& raw) { m_recorder.write(raw); });
    showState(m_session.state());
    return true;
}

void EyeTrackerDock::disconnectSource() {
    const bool wasOpen = m_session.state() != GazeSource::State::Closed;
    m_session.stop(); // emits nothing: say it here
    showState(GazeSource::State::Closed);
    if (wasOpen)
        emit connectionStateChanged(GazeSource::State::Closed);
}

bool EyeTrackerDock::isActive() const {
    const GazeSource::State s = m_session.state();
    return s == GazeSource::State::Connecting || s == GazeSource::State::Connected ||
           s == GazeSource::State::Reconnecting;
}

void EyeTrackerDock::onConnectClicked() {
    if (isActive()) {
        disconnectSource();
        return;
    }
    if (scheme().isEmpty()) {
        showError(tr("No gaze source to connect to: no plugins were found."));
        return;
    }
    if (scheme() == Replay && m_replayFile->text().trimmed().isEmpty()) {
        showError(tr("Choose a recording (a CSV with the header t,x,y,valid) first."));
        return;
    }
    connectSource(sourceString());
}

void EyeTrackerDock::browseReplayFile() {
    const QString path = QFileDialog::getOpenFileName(this, tr("Gaze recording"), m_replayFile->text(),
                                                      tr("Gaze recordings (*.csv);;All files (*)"));
    if (!path.isEmpty())
        m_replayFile->setText(path);
}

void EyeTrackerDock::onPoint(const GazeSample& smoothed) { emit gazePoint(smoothed.x, smoothed.y, smoothed.valid); }

void EyeTrackerDock::onStateChanged(GazeSource::State state) {
    showState(state);
    emit connectionStateChanged(state);
}

void EyeTrackerDock::showState(GazeSource::State state) {
    switch (state) {
    case GazeSource::State::Closed:
        m_state->setText(tr("Not connected"));
        break;
    case GazeSource::State::Connecting:
        m_state->setText(tr("Connecting to %1…").arg(m_activeSource));
        break;
    case GazeSource::State::Connected:
        m_state->setText(tr("Connected to %1").arg(m_activeSource));
        break;
    case GazeSource::State::Reconnecting:
        m_state->setText(tr("Connection lost, reconnecting to %1…").arg(m_activeSource));
        break;
    case GazeSource::State::Finished:
        m_state->setText(tr("Finished: %1 has no more samples").arg(m_activeSource));
        break;
    }
    m_connect->setText(isActive() ? tr("Disconnect") : tr("Connect"));
}

void EyeTrackerDock::showError(const QString& message) {
    if (message.isEmpty()) {
        m_recentErrors.clear();
    } else {
        m_recentErrors << message;
        while (m_recentErrors.size() > RecentErrorCount)
            m_recentErrors.removeFirst();
    }
    m_error->setText(message);
    m_error->setToolTip(m_recentErrors.join(QLatin1Char('\n')));
    m_error->setVisible(!message.isEmpty());
}

GazeSmoother::Settings EyeTrackerDock::smoothing() const {
    return {m_minCutoff->value(), m_beta->value(), m_derivativeCutoff->value()};
}

void EyeTrackerDock::setSmoothing(GazeSmoother::Settings settings) {
    {
        const QSignalBlocker a(m_minCutoff), b(m_beta), c(m_derivativeCutoff);
        m_minCutoff->setValue(settings.minCutoffHz);
        m_beta->setValue(settings.beta);
        m_derivativeCutoff->setValue(settings.derivativeCutoffHz);
    }
    m_session.setSmoothing(smoothing()); // as the spin boxes clamped it
}

void EyeTrackerDock::onSmoothingEdited() {
    m_session.setSmoothing(smoothing());
    emit smoothingChanged(smoothing());
}

bool EyeTrackerDock::governorEnabled() const { return m_governor->isChecked(); }

double EyeTrackerDock::targetFps() const { return m_targetFps->value(); }

void EyeTrackerDock::setGovernor(bool enabled, double fps) {
    const QSignalBlocker a(m_governor), b(m_targetFps);
    m_governor->setChecked(enabled);
    m_targetFps->setValue(fps);
}

void EyeTrackerDock::emitGovernor() { emit governorChanged(governorEnabled(), targetFps()); }

void EyeTrackerDock::setRecordPath(const QString& path) { m_recordPath = path; }

bool EyeTrackerDock::startRecording(const QString& path) {
    if (!m_recorder.start(path)) {
        showError(m_recorder.errorString());
        return false;
    }
    m_record->setText(tr("Stop recording"));
    return true;
}

void EyeTrackerDock::stopRecording() {
    m_recorder.stop();
    m_record->setText(tr("Record…"));
}

void EyeTrackerDock::onRecordClicked() {
    if (m_recorder.isRecording()) {
        stopRecording();
        return;
    }
    const QString path = !m_recordPath.isEmpty()
                             ? m_recordPath
                             : QFileDialog::getSaveFileName(this, tr("Record gaze to"), QStringLiteral("gaze.csv"),
                                                            tr("Gaze recordings (*.csv)"));
    if (!path.isEmpty())
        startRecording(path);
}

} // namespace fovea
