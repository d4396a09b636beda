#pragma once

#include "GazeSource.h"
#include "OpenGazeRecord.h"

#include <QByteArray>
#include <QTcpSocket>
#include <QTimer>

#include <chrono>

namespace fovea {

// A client of Gazepoint's Open Gaze API over TCP. On each connection it
// enables the fixation point of gaze and the data stream, then turns every
// <REC …/> line into a sample (t: when it arrived). Malformed lines are
// reported and skipped. After a drop, or a failed attempt, it tries again
// with a doubling back-off; open() itself only fails on a bad address.
class OpenGazeSource : public GazeSource {
    Q_OBJECT
  public:
    static constexpr quint16 DefaultPort = 4242;

    struct Timing {
        std::chrono::milliseconds firstRetry{250};
        std::chrono::milliseconds maxRetry{5000};
        std::chrono::milliseconds connectTimeout{5000};
    };

    OpenGazeSource(QString host, quint16 port, QObject* parent = nullptr);
    ~OpenGazeSource() override;

    void setTiming(Timing timing) { m_timing = timing; }
    QString host() const { return m_host; }
    quint16 port() const { return m_port; }

  protected:
    bool openSource() override;
    void closeSource() override;

  private:
    void connectNow();
    void onConnected();
    void onReadyRead();
    void onSocketStateChanged(QAbstractSocket::SocketState socketState);
    void onSocketError(QAbstractSocket::SocketError error);
    void onConnectTimeout();
    void scheduleRetry();
    void handleLine(const QByteArray& line);
    QString address() const;

    QString m_host;
    quint16 m_port;
    Timing m_timing;
    QTcpSocket m_socket;
    QTimer m_retryTimer, m_connectTimer;
    OpenGazeLineReader m_lines;
    std::chrono::milliseconds m_nextRetry{0};
    bool m_closing = false;
};

} // namespace fovea
