#include "GazeSource.h"

namespace fovea {

GazeSource::GazeSource(QObject* parent) : QObject(parent) {}

GazeSource::~GazeSource() = default;

bool GazeSource::open() {
    if (m_state != State::Closed)
        return true;
    m_error.clear();
    m_clock.start();
    if (openSource())
        return true;
    closeSource();
    setState(State::Closed);
    return false;
}

void GazeSource::close() {
    if (m_state == State::Closed)
        return;
    closeSource();
    setState(State::Closed);
}

void GazeSource::setState(State state) {
    if (state == m_state)
        return;
    m_state = state;
    emit stateChanged(state);
}

bool GazeSource::fail(const QString& message) {
    m_error = message;
    return false;
}

void GazeSource::reportError(const QString& message) {
    m_error = message;
    emit errorOccurred(message);
}

double GazeSource::elapsedSeconds() const {
    return m_clock.isValid() ? double(m_clock.nsecsElapsed()) * 1e-9 : 0.0;
}

} // namespace fovea
