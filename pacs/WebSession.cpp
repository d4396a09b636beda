#include "WebSession.h"

#include <QEventLoop>
#include <QFile>
#include <QHttpMultiPart>
#include <QNetworkAccessManager>
#include <QNetworkReply>
#include <QNetworkRequest>
#include <QSslCertificate>
#include <QSslConfiguration>
#include <QSslError>
#include <QStringList>
#include <QUrl>
#include <algorithm>
#include <filesystem>
#include <string_view>
#include <vector>

namespace fovea {

QByteArray readSecretFile(const std::string& path, const char* what) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw PacsError(std::string("the ") + what + " file " + path +
                        " is not a regular file (or does not exist)");
    QFile file(QString::fromStdString(path));
    if (file.size() > 64 * 1024 || !file.open(QIODevice::ReadOnly))
        throw PacsError(std::string("cannot read the ") + what + " file " + path +
                        (file.size() > 64 * 1024 ? ": it is larger than 64 KiB" : ""));
    QByteArray secret = file.read(64 * 1024);
    while (secret.endsWith('\n') || secret.endsWith('\r'))
        secret.chop(1);
    if (secret.isEmpty())
        throw PacsError(std::string("the ") + what + " file " + path + " is empty");
    if (secret.contains('\n') || secret.contains('\r') || secret.contains('\0'))
        throw PacsError(std::string("the ") + what + " file " + path + " holds more than one line");
    return secret;
}

namespace {

// What has arrived, handed on through one reused buffer: a fresh buffer a
// chunk (readAll) faulted in new pages for every megabyte of a series.
bool streamOut(QNetworkReply& reply, const WebSession::Stream& stream) {
    thread_local std::vector<char> chunk(1 << 20);
    for (qint64 n; (n = reply.read(chunk.data(), qint64(chunk.size()))) > 0;)
        if (!stream.onData(std::string_view(chunk.data(), size_t(n))))
            return false;
    return true;
}

} // namespace

WebSession::WebSession(const PacsNode& node, const PacsSettings& settings)
    : m_node(node), m_settings(settings), m_network(std::make_unique<QNetworkAccessManager>()) {
    const WebAccess& a = node.access;
    if (!a.tokenFile.empty() && !a.user.empty())
        throw PacsError("give a user and password file, or a token file, not both");
    if (!a.tokenFile.empty())
        m_authorization = "Bearer " + readSecretFile(a.tokenFile, "token");
    else if (!a.user.empty()) {
        if (a.passwordFile.empty())
            throw PacsError("the user " + a.user + " needs a password file (--password-file)");
        if (a.user.find(':') != std::string::npos)
            throw PacsError("a user name for HTTP basic authentication holds no ':'");
        m_authorization = "Basic " + (QByteArray::fromStdString(a.user) + ':' +
                                      readSecretFile(a.passwordFile, "password"))
                                         .toBase64();
    } else if (!a.passwordFile.empty())
        throw PacsError("a password file needs a user (--user)");
    if (!a.caFile.empty()) {
        if (!node.tls)
            throw PacsError("a CA file is for https: " + nodeName(node) + " is plain http");
        std::error_code ec;
        if (!std::filesystem::is_regular_file(a.caFile, ec))
            throw PacsError("the CA file " + a.caFile +
                            " is not a regular file (or does not exist)");
        const QList<QSslCertificate> cas =
            QSslCertificate::fromPath(QString::fromStdString(a.caFile), QSsl::Pem);
        if (cas.isEmpty())
            throw PacsError("the CA file " + a.caFile + " holds no PEM certificate");
    }
}

WebSession::~WebSession() = default;

std::string WebSession::where() const {
    return fovea::where(m_node);
}

WebReply WebSession::get(const QByteArray& relative, const Headers& headers, const Stream& stream,
                         qint64 maxBodyBytes) {
    return send("GET", relative, headers, nullptr, stream, maxBodyBytes);
}

WebReply WebSession::post(const QByteArray& relative, const Headers& headers, QHttpMultiPart* body,
                          qint64 maxBodyBytes) {
    return send("POST", relative, headers, body, {}, maxBodyBytes);
}

WebReply WebSession::send(const QByteArray& verb, const QByteArray& relative,
                          const Headers& headers, QHttpMultiPart* body, const Stream& stream,
                          qint64 maxBodyBytes) {
    QUrl url;
    url.setScheme(m_node.tls ? "https" : "http");
    url.setHost(QString::fromStdString(m_node.host));
    url.setPort(m_node.port);
    const QByteArray target = QByteArray::fromStdString(m_node.path) + relative;
    const qsizetype query = target.indexOf('?');
    // The path is the node's (checked printable at parse) and UIDs; the query is encoded already.
    url.setPath(QString::fromUtf8(query >= 0 ? target.left(query) : target), QUrl::TolerantMode);
    if (query >= 0)
        url.setQuery(QString::fromUtf8(target.mid(query + 1)), QUrl::TolerantMode);
    if (!url.isValid())
        throw PacsError("cannot make a URL of " + where() + " and " + relative.toStdString());
    QNetworkRequest request(url);
    for (const auto& [name, value] : headers)
        request.setRawHeader(name, value);
    if (!m_authorization.isEmpty())
        request.setRawHeader("Authorization", m_authorization);
    request.setTransferTimeout(
        1000 * std::max(m_settings.connectTimeoutSeconds, m_settings.dimseTimeoutSeconds));
    if (m_node.tls) {
        QSslConfiguration tls = QSslConfiguration::defaultConfiguration();
        if (!m_node.access.caFile.empty())
            tls.setCaCertificates(
                QSslCertificate::fromPath(QString::fromStdString(m_node.access.caFile), QSsl::Pem));
        request.setSslConfiguration(tls);
    }
    QNetworkReply* reply = body ? m_network->sendCustomRequest(request, verb, body)
                                : m_network->sendCustomRequest(request, verb);
    std::unique_ptr<QNetworkReply> owner(reply);
    WebReply out;
    QStringList tlsErrors;
    bool headSeen = false, tooLarge = false;
    QEventLoop loop;
    QObject::connect(reply, &QNetworkReply::sslErrors, &loop,
                     [&tlsErrors](const QList<QSslError>& errors) {
                         for (const QSslError& e : errors)
                             tlsErrors << e.errorString();
                     });
    const auto head = [&] {
        if (headSeen)
            return true;
        headSeen = true;
        out.status = reply->attribute(QNetworkRequest::HttpStatusCodeAttribute).toInt();
        out.contentType = reply->header(QNetworkRequest::ContentTypeHeader).toByteArray();
        return !stream.onHead || stream.onHead(out.status, out.contentType);
    };
    QObject::connect(reply, &QNetworkReply::readyRead, &loop, [&] {
        if (!head()) {
            m_cancelled = true;
            reply->abort();
            return;
        }
        if (stream.onData && out.status >= 200 && out.status < 300) {
            if (!streamOut(*reply, stream)) {
                m_cancelled = true;
                reply->abort();
            }
            return;
        }
        out.body += reply->readAll();
        if (out.body.size() > maxBodyBytes) {
            tooLarge = true;
            reply->abort();
        }
    });
    QObject::connect(reply, &QNetworkReply::finished, &loop, &QEventLoop::quit);
    if (!reply->isFinished())
        loop.exec();
    if (m_cancelled)
        return out;
    if (tooLarge)
        throw PacsError(where() + " answered with more than " + std::to_string(maxBodyBytes >> 20) +
                        " MiB where a short answer was due");
    const QNetworkReply::NetworkError error = reply->error();
    if (!tlsErrors.isEmpty())
        throw PacsError("the TLS connection to " + where() +
                        " is not trusted: " + tlsErrors.join("; ").toStdString() +
                        (m_node.access.caFile.empty()
                             ? " (give the authority's certificate with --ca-file)"
                             : " (with the CA file " + m_node.access.caFile + ")"));
    if (!headSeen && reply->attribute(QNetworkRequest::HttpStatusCodeAttribute).isValid())
        head();
    if (out.status == 0) {
        const std::string why = error == QNetworkReply::OperationCanceledError
                                    ? "no answer within " +
                                          std::to_string(std::max(m_settings.connectTimeoutSeconds,
                                                                  m_settings.dimseTimeoutSeconds)) +
                                          " s"
                                    : reply->errorString().toStdString();
        throw PacsError("cannot reach " + where() + ": " + why);
    }
    if (!stream.onData || out.status < 200 || out.status >= 300)
        out.body += reply->readAll();
    else if (!streamOut(*reply, stream))
        m_cancelled = true;
    if (out.status == 401)
        throw PacsError(where() + " refused the credentials (HTTP 401)" +
                        (m_authorization.isEmpty()
                             ? ": it asks for a user and password file, or a token file"
                             : ": check the user and the password or token file"));
    if (out.status == 403)
        throw PacsError(where() + " forbids this to these credentials (HTTP 403)");
    if (out.status >= 200 && out.status < 300 && error != QNetworkReply::NoError)
        throw PacsError("the answer of " + where() +
                        " broke off: " + reply->errorString().toStdString());
    return out;
}

} // namespace fovea
