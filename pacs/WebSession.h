#pragma once

#include "PacsNode.h"

#include <QByteArray>
#include <QList>
#include <QPair>
#include <functional>
#include <memory>
#include <string_view>

class QHttpMultiPart;
class QNetworkAccessManager;

namespace fovea {

// One HTTP exchange's outcome: the status, the content type and (unless
// streamed) the body.
struct WebReply {
    int status = 0;
    QByteArray contentType;
    QByteArray body;
};

// HTTP to one DICOMweb service, for the calls of DicomWebClient: the
// node's authentication (basic or bearer, the secret read from its file
// per session, never logged), TLS with the node's CA file, the settings'
// timeouts as an inactivity limit, and cancel. Requests are synchronous:
// each runs a local event loop in the calling thread (any QThread, the
// pool's included). Failures to reach or to be let in are PacsError in
// plain words; an HTTP status is the caller's to judge.
class WebSession {
  public:
    WebSession(const PacsNode& node, const PacsSettings& settings);
    ~WebSession();
    WebSession(const WebSession&) = delete;
    WebSession& operator=(const WebSession&) = delete;

    using Headers = QList<QPair<QByteArray, QByteArray>>;
    // `onHead` sees the status and content type before the body; `onData`
    // takes the body as it arrives instead of WebReply::body, and returns
    // false to cancel (the exchange is aborted; `cancelled` says so).
    struct Stream {
        std::function<bool(int status, const QByteArray& contentType)> onHead;
        std::function<bool(std::string_view bytes)> onData;
    };
    // `relative` is appended to the node's path ("/studies?..."). A body
    // collected without onData is refused past maxBodyBytes.
    WebReply get(const QByteArray& relative, const Headers& headers, const Stream& stream = {},
                 qint64 maxBodyBytes = 64 << 20);
    WebReply post(const QByteArray& relative, const Headers& headers, QHttpMultiPart* body,
                  qint64 maxBodyBytes = 64 << 20);
    bool cancelled() const { return m_cancelled; }
    std::string where() const;

  private:
    WebReply send(const QByteArray& verb, const QByteArray& relative, const Headers& headers,
                  QHttpMultiPart* body, const Stream& stream, qint64 maxBodyBytes);

    PacsNode m_node;
    PacsSettings m_settings;
    QByteArray m_authorization;
    std::unique_ptr<QNetworkAccessManager> m_network;
    bool m_cancelled = false;
};

// A secret from its file: a regular file of at most 64 KiB, its last line
// end dropped; throws PacsError naming the file (never its content).
QByteArray readSecretFile(const std::string& path, const char* what);

} // namespace fovea
