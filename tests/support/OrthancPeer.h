#pragma once

// A real PACS for the network suites: Debian's Orthanc, started on
// 127.0.0.1 in a temporary folder with a generated configuration (free
// ports, its own AE title, Fovea registered for C-MOVE), filled over its
// REST API, and stopped (or killed) by the test. Nothing leaves loopback.

#include <QDir>
#include <QEventLoop>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QNetworkAccessManager>
#include <QNetworkReply>
#include <QProcess>
#include <QStandardPaths>
#include <QTcpServer>
#include <QTcpSocket>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <cstdint>

#include <csignal>
#include <sys/prctl.h>

namespace fovea::test {

// A port nobody listens on right now (the kernel's choice).
inline uint16_t freePort() {
    QTcpServer server;
    if (!server.listen(QHostAddress::LocalHost, 0))
        return 0;
    return uint16_t(server.serverPort());
}

class OrthancPeer {
  public:
    static constexpr const char* AeTitle = "ORTHANC";

    // `foveaAeTitle` at `foveaPort` is the C-MOVE destination Orthanc knows.
    OrthancPeer(const QString& foveaAeTitle, uint16_t foveaPort)
        : m_httpPort(freePort()), m_dicomPort(freePort()), m_foveaAe(foveaAeTitle),
          m_foveaPort(foveaPort) {}
    ~OrthancPeer() { stop(); }
    OrthancPeer(const OrthancPeer&) = delete;
    OrthancPeer& operator=(const OrthancPeer&) = delete;

    // Before start(): the DICOMweb plugin on at /dicom-web, HTTP basic
    // authentication for `user` (empty: none), and https with the PEM file
    // (key and certificate) `tlsPem` (empty: plain http). Bookworm's
    // Orthanc 1.10 crashes on its first https connection (CivetWeb 1.15
    // calls an OpenSSL 1.1 function OpenSSL 3 no longer has: SIGSEGV at
    // address 0 in a civetweb-worker), so https is terminated by socat in
    // front of its plain port, as a hospital's reverse proxy would.
    void enableDicomWeb(const QString& user = {}, const QString& password = {},
                        const QString& tlsPem = {}) {
        m_dicomWeb = true;
        m_user = user;
        m_password = password;
        m_tlsPem = tlsPem;
    }
    static QString dicomWebPlugin() { return "/usr/share/orthanc/plugins/libOrthancDicomWeb.so"; }
    QString webNode() const {
        return QString("dicomweb+%1://127.0.0.1:%2/dicom-web")
            .arg(m_tlsPem.isEmpty() ? "http" : "https")
            .arg(m_tlsPem.isEmpty() ? m_httpPort : m_tlsPort);
    }
    uint16_t httpPort() const { return m_httpPort; }

    static QString executable() {
        return QStandardPaths::findExecutable("Orthanc",
                                              {"/usr/sbin", "/usr/bin", "/usr/local/bin"});
    }

    // Starts Orthanc and waits until its REST API answers; the reason in *error when not.
    bool start(QString* error) {
        if (executable().isEmpty()) {
            *error =
                "Orthanc is not installed (packaging/install-deps.sh installs Debian's orthanc)";
            return false;
        }
        if (!m_dir.isValid() || m_httpPort == 0 || m_dicomPort == 0) {
            *error = "no temporary folder or free port for Orthanc";
            return false;
        }
        if (m_dicomWeb && !QFile::exists(dicomWebPlugin())) {
            *error = "Orthanc's DICOMweb plugin is not installed (packaging/install-deps.sh "
                     "installs Debian's orthanc-dicomweb)";
            return false;
        }
        const QString db = m_dir.filePath("db");
        QJsonObject config{
            {"Name", "FoveaTestPacs"},
            {"StorageDirectory", db},
            {"IndexDirectory", db},
            {"HttpPort", int(m_httpPort)},
            {"DicomPort", int(m_dicomPort)},
            {"DicomAet", AeTitle},
            {"RemoteAccessAllowed", false},
            {"AuthenticationEnabled", false},
            {"DicomCheckCalledAet", true},
            {"Plugins", QJsonArray()},
            // No database write per image sent (a commit each, tens of ms on a slow disk).
            {"LogExportedResources", false},
            {"SaveJobs", false},
            {"DicomModalities",
             QJsonObject{{"fovea", QJsonArray{m_foveaAe, "127.0.0.1", int(m_foveaPort)}}}},
        };
        if (m_dicomWeb) {
            config["Plugins"] = QJsonArray{dicomWebPlugin()};
            config["DicomWeb"] = QJsonObject{{"Enable", true}, {"Root", "/dicom-web/"}};
        }
        if (!m_user.isEmpty()) {
            config["AuthenticationEnabled"] = true;
            config["RegisteredUsers"] = QJsonObject{{m_user, m_password}};
        }
        QFile file(m_dir.filePath("orthanc.json"));
        if (!file.open(QIODevice::WriteOnly) || file.write(QJsonDocument(config).toJson()) < 0) {
            *error = "cannot write Orthanc's configuration";
            return false;
        }
        file.close();
        m_process.setWorkingDirectory(m_dir.path());
        // Orthanc's DICOM sockets are DCMTK's: without Nagle, as a tuned PACS runs (see prepareDcmtkNetwork).
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert("TCP_NODELAY", "1");
        m_process.setProcessEnvironment(env);
        // Orthanc goes with the test, even when the test crashes.
        m_process.setChildProcessModifier([] { prctl(PR_SET_PDEATHSIG, SIGTERM); });
        m_process.setProcessChannelMode(QProcess::MergedChannels);
        m_process.setStandardOutputFile(m_dir.filePath("orthanc.log"));
        m_process.start(executable(), {file.fileName()});
        if (!m_process.waitForStarted(10000)) {
            *error = "Orthanc did not start: " + m_process.errorString();
            return false;
        }
        if (!m_tlsPem.isEmpty() && !startTlsFront(error))
            return false;
        // Its REST API answers before its DICOM server listens: wait for both.
        for (int i = 0; i < 300; ++i) {
            if (get("/system").contains("DicomAet") && dicomListening() &&
                (m_tlsPem.isEmpty() || listening(m_tlsPort)))
                return true;
            if (m_process.state() != QProcess::Running)
                break;
            QTest::qWait(100);
        }
        *error = "Orthanc did not answer on port " + QString::number(m_httpPort) + ": " + log();
        return false;
    }

    void stop() {
        if (m_tlsFront.state() != QProcess::NotRunning) {
            m_tlsFront.kill();
            m_tlsFront.waitForFinished(5000);
        }
        if (m_process.state() == QProcess::NotRunning)
            return;
        m_process.terminate();
        if (!m_process.waitForFinished(10000))
            kill();
    }
    // As a crash would: no goodbye on any association.
    void kill() {
        m_process.kill();
        m_process.waitForFinished(10000);
    }

    // Stores a DICOM file over the REST API; false when Orthanc refused it.
    bool upload(const QString& path) {
        QFile f(path);
        if (!f.open(QIODevice::ReadOnly))
            return false;
        return request("POST", "/instances", f.readAll()).contains("\"Status\"");
    }
    QByteArray get(const QString& path) { return request("GET", path, {}); }

    uint16_t dicomPort() const { return m_dicomPort; }
    QString node() const { return QString("%1@127.0.0.1:%2").arg(AeTitle).arg(m_dicomPort); }
    QString log() const {
        QFile f(m_dir.filePath("orthanc.log"));
        return f.open(QIODevice::ReadOnly) ? QString::fromUtf8(f.readAll().right(2000)) : QString();
    }

  private:
    bool dicomListening() const { return listening(m_dicomPort); }
    static bool listening(uint16_t port) {
        QTcpSocket socket;
        socket.connectToHost(QHostAddress::LocalHost, port);
        const bool up = socket.waitForConnected(500);
        socket.abort();
        return up;
    }

    bool startTlsFront(QString* error) {
        const QString socat = QStandardPaths::findExecutable("socat");
        if (socat.isEmpty()) {
            *error = "socat is not installed (packaging/install-deps.sh installs it)";
            return false;
        }
        m_tlsPort = freePort();
        m_tlsFront.setChildProcessModifier([] { prctl(PR_SET_PDEATHSIG, SIGTERM); });
        m_tlsFront.setProcessChannelMode(QProcess::MergedChannels);
        m_tlsFront.setStandardOutputFile(m_dir.filePath("socat.log"));
        m_tlsFront.start(socat, {QString("OPENSSL-LISTEN:%1,bind=127.0.0.1,reuseaddr,fork,cert=%2,verify=0")
                                     .arg(m_tlsPort)
                                     .arg(m_tlsPem),
                                 QString("TCP:127.0.0.1:%1").arg(m_httpPort)});
        if (!m_tlsFront.waitForStarted(10000)) {
            *error = "socat did not start: " + m_tlsFront.errorString();
            return false;
        }
        return true;
    }

    QByteArray request(const QByteArray& verb, const QString& path, const QByteArray& body) {
        QNetworkRequest r(QUrl(QString("http://127.0.0.1:%1%2").arg(m_httpPort).arg(path)));
        r.setHeader(QNetworkRequest::ContentTypeHeader, "application/dicom");
        if (!m_user.isEmpty())
            r.setRawHeader("Authorization",
                           "Basic " + (m_user + ":" + m_password).toUtf8().toBase64());
        QNetworkReply* reply = m_network.sendCustomRequest(r, verb, body);
        QEventLoop loop;
        QObject::connect(reply, &QNetworkReply::finished, &loop, &QEventLoop::quit);
        QTimer::singleShot(30000, &loop, &QEventLoop::quit);
        loop.exec();
        const QByteArray out = reply->isFinished() && reply->error() == QNetworkReply::NoError
                                   ? reply->readAll()
                                   : QByteArray();
        reply->abort();
        reply->deleteLater();
        return out;
    }

    QTemporaryDir m_dir;
    uint16_t m_httpPort, m_dicomPort;
    QString m_foveaAe;
    uint16_t m_foveaPort;
    QProcess m_process;
    QNetworkAccessManager m_network;
    bool m_dicomWeb = false;
    QString m_user, m_password, m_tlsPem;
    uint16_t m_tlsPort = 0;
    QProcess m_tlsFront;
};

} // namespace fovea::test
