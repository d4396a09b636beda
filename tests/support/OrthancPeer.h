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
        const QString db = m_dir.filePath("db");
        const QJsonObject config{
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
        // Its REST API answers before its DICOM server listens: wait for both.
        for (int i = 0; i < 300; ++i) {
            if (get("/system").contains("DicomAet") && dicomListening())
                return true;
            if (m_process.state() != QProcess::Running)
                break;
            QTest::qWait(100);
        }
        *error = "Orthanc did not answer on port " + QString::number(m_httpPort) + ": " + log();
        return false;
    }

    void stop() {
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
    bool dicomListening() const {
        QTcpSocket socket;
        socket.connectToHost(QHostAddress::LocalHost, m_dicomPort);
        const bool up = socket.waitForConnected(500);
        socket.abort();
        return up;
    }

    QByteArray request(const QByteArray& verb, const QString& path, const QByteArray& body) {
        QNetworkRequest r(QUrl(QString("http://127.0.0.1:%1%2").arg(m_httpPort).arg(path)));
        r.setHeader(QNetworkRequest::ContentTypeHeader, "application/dicom");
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
};

} // namespace fovea::test
