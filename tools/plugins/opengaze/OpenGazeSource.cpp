#include "OpenGazeSource.h"

#include "OpenGazeRecord.h"

#include <algorithm>

namespace fovea {
namespace {

// What Qt may hold unread for us. Unset, it is unlimited: a peer flooding
// while the event loop is busy (a long render) would fill memory.
constexpr qint64 MaxUnreadBytes = 1 << 20;

const QByteArray EnableCommands = "<SET ID=\"ENABLE_SEND_POG_FIX\" STATE=\"1\" />\r\n"
                                  "<SET ID=\"ENABLE_SEND_DATA\" STATE=\"1\" />\r\n";

} // namespace

OpenGazeSource::OpenGazeSource(QString host, quint16 port, QObject* parent)
    : GazeSource(parent), m_host(std::move(host)), m_port(port) {
    m_retryTimer.setSingleShot(true);
    m_connectTimer.setSingleShot(true);
    connect(&m_retryTimer, &QTimer::timeout, this, &OpenGazeSource::connectNow);
    connect(&m_connectTimer, &QTimer::timeout, this, &OpenGazeSource::onConnectTimeout);
    connect(&m_socket, &QTcpSocket::connected, this, &OpenGazeSource::onConnected);
    connect(&m_socket, &QTcpSocket::readyRead, this, &OpenGazeSource::onReadyRead);
    connect(&m_socket, &QTcpSocket::stateChanged, this, &OpenGazeSource::onSocketStateChanged);
    connect(&m_socket, &QTcpSocket::errorOccurred, this, &OpenGazeSource::onSocketError);
    m_socket.setReadBufferSize(MaxUnreadBytes);
}

OpenGazeSource::~OpenGazeSource() {
    // The socket outlives the timers (member order) and signals as it goes
    // down: let nothing reach this half-destroyed object.
    m_socket.disconnect(this);
    m_socket.abort();
}

QString OpenGazeSource::address() const { return QStringLiteral("%1:%2").arg(m_host).arg(m_port); }

bool OpenGazeSource::openSource() {
    m_nextRetry = m_timing.firstRetry;
    setState(State::Connecting);
    connectNow();
    return true;
}

void OpenGazeSource::closeSource() {
    m_closing = true;
    m_retryTimer.stop();
    m_connectTimer.stop();
    m_socket.abort();
    m_lines.clear();
    m_closing = false;
}

void OpenGazeSource::connectNow() {
    m_closing = true; // a leftover socket going down is no new drop
    m_socket.abort();
    m_closing = false;
    m_lines.clear();
    m_connectTimer.start(m_timing.connectTimeout);
    m_socket.connectToHost(m_host, m_port);
}

void OpenGazeSource::onConnected() {
    m_connectTimer.stop();
    m_nextRetry = m_timing.firstRetry;
    m_socket.setSocketOption(QAbstractSocket::LowDelayOption, 1);
    m_socket.write(EnableCommands);
    setState(State::Connected);
}

void OpenGazeSource::onConnectTimeout() {
    if (m_socket.state() == QAbstractSocket::ConnectedState)
        return;
    reportError(QStringLiteral("%1: no answer within %2 ms").arg(address()).arg(m_timing.connectTimeout.count()));
    m_socket.abort();
    scheduleRetry();
}

void OpenGazeSource::onSocketStateChanged(QAbstractSocket::SocketState socketState) {
    if (socketState != QAbstractSocket::UnconnectedState || m_closing)
        return;
    m_connectTimer.stop();
    if (state() == State::Connected)
        setState(State::Reconnecting);
    scheduleRetry();
}

void OpenGazeSource::onSocketError(QAbstractSocket::SocketError error) {
    if (m_closing)
        return;
    if (error == QAbstractSocket::RemoteHostClosedError)
        reportError(QStringLiteral("%1: the tracker closed the connection").arg(address()));
    else
        reportError(QStringLiteral("%1: %2").arg(address(), m_socket.errorString()));
}

void OpenGazeSource::scheduleRetry() {
    if (m_retryTimer.isActive() || state() == State::Closed)
        return;
    m_retryTimer.start(m_nextRetry);
    m_nextRetry = std::min(m_nextRetry * 2, m_timing.maxRetry);
}

void OpenGazeSource::onReadyRead() {
    for (const OpenGazeLineReader::Line& line : m_lines.feed(m_socket.readAll())) {
        if (line.tooLong)
            reportError(QStringLiteral("%1: dropped a line longer than %2 bytes (no record is that long)")
                            .arg(address())
                            .arg(MaxOpenGazeLineBytes));
        else
            handleLine(line.bytes);
        if (state() == State::Closed)
            return; // a receiver closed us
    }
}

void OpenGazeSource::handleLine(const QByteArray& line) {
    if (line.trimmed().isEmpty())
        return;
    const OpenGazeRecord record = parseOpenGazeRecord(line);
    switch (record.kind) {
    case OpenGazeRecord::Kind::Gaze:
        emit sampleReady(GazeSample{elapsedSeconds(), record.x, record.y, record.valid});
        break;
    case OpenGazeRecord::Kind::Malformed:
    case OpenGazeRecord::Kind::Nack:
        reportError(QStringLiteral("%1: %2").arg(address(), record.why));
        break;
    case OpenGazeRecord::Kind::Ack:
    case OpenGazeRecord::Kind::Ignored:
        break;
    }
}

} // namespace fovea
