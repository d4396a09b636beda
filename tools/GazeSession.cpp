#include "GazeSession.h"

namespace fovea {

GazeSession::GazeSession(QObject* parent) : QObject(parent) {}

GazeSession::~GazeSession() { stop(); }

GazeSource::State GazeSession::state() const {
    const GazeSource* source = m_source.data(); // read once: a QPointer may turn null
    return source ? source->state() : GazeSource::State::Closed;
}

bool GazeSession::start(const QString& source) {
    stop();
    m_error.clear();
    m_hasConnected = false;
    m_smoother.reset();
    m_last = GazeSample{};
    GazeSource* created = m_loader.create(source, this, &m_error);
    if (!created)
        return false;
    m_source = created;
    connect(created, &GazeSource::sampleReady, this, &GazeSession::onSample);
    connect(created, &GazeSource::stateChanged, this, &GazeSession::onStateChanged);
    connect(created, &GazeSource::errorOccurred, this, &GazeSession::onError);
    if (created->open())
        return true;
    m_error = created->errorString();
    stop();
    return false;
}

void GazeSession::stop() {
    if (!m_source)
        return;
    GazeSource* source = m_source;
    m_source = nullptr;
    source->disconnect(this);
    source->close();
    // Deferred: stop() may run inside one of the source's own signals.
    source->deleteLater();
}

void GazeSession::onSample(const GazeSample& raw) {
    m_last = m_smoother.push(raw);
    emit pointReady(m_last);
}

void GazeSession::onStateChanged(GazeSource::State state) {
    if (state == GazeSource::State::Connected)
        m_hasConnected = true;
    emit stateChanged(state);
}

void GazeSession::onError(const QString& message) {
    m_error = message;
    emit errorOccurred(message);
}

} // namespace fovea
