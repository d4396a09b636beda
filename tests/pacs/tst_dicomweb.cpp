// Fovea's DICOMweb client against a real Orthanc with its DICOMweb plugin
// on 127.0.0.1, authentication on: QIDO-RS answers what C-FIND answers at
// each level, WADO-RS retrieves a CT and an Enhanced MR byte for byte as
// Orthanc holds them, STOW-RS stores an export that C-FIND and QIDO-RS
// then find with its pixels exact; wrong credentials, a dead server, a
// cancelled retrieve, and https with the right and a wrong CA.
#include "DicomTestUtil.h"
#include "DicomWriter.h"
#include "FoveaProcess.h"
#include "OrthancPeer.h"
#include "PacsClient.h"
#include "SecondaryCapture.h"
#include "StudyTestData.h"
#include "VolumeLoader.h"

#include <QDir>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QTest>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <functional>
#include <set>

using namespace fovea;

namespace {

struct StoredSeries {
    std::string studyUid, seriesUid, folder;
    std::vector<std::string> files;
};

void expectPacsError(const std::function<void()>& call, const char* because) {
    try {
        call();
        QFAIL(qPrintable(QString("no error, expected one saying '%1'").arg(because)));
    } catch (const PacsError& e) {
        QVERIFY2(QString(e.what()).contains(because), e.what());
    }
}

QByteArray contentOf(const QString& path) {
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

// Records as comparable sets of "keyword=value" lines (answers come in any order).
std::set<std::string> asSet(const std::vector<DicomRecord>& records) {
    std::set<std::string> out;
    for (const DicomRecord& r : records) {
        std::string line;
        for (const auto& [k, v] : r)
            line += k + "=" + v + ";";
        out.insert(line);
    }
    return out;
}

void writeText(const QString& path, const QByteArray& text) {
    QFile f(path);
    QVERIFY(f.open(QIODevice::WriteOnly) && f.write(text) == text.size());
}

// A self-signed certificate for 127.0.0.1 (its own CA), key and
// certificate in one PEM as Orthanc wants it; the certificate alone is `ca`.
bool makeCertificate(const QString& dir, const QString& name, QString* pem, QString* ca) {
    const QString key = dir + "/" + name + ".key", cert = dir + "/" + name + ".crt";
    QProcess openssl;
    openssl.start("openssl", {"req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", key,
                              "-out", cert, "-days", "2", "-subj", "/CN=127.0.0.1", "-addext",
                              "subjectAltName=IP:127.0.0.1"});
    if (!openssl.waitForFinished(60000) || openssl.exitCode() != 0)
        return false;
    *pem = dir + "/" + name + ".pem";
    *ca = cert;
    QFile out(*pem);
    return out.open(QIODevice::WriteOnly) && out.write(contentOf(key) + contentOf(cert)) > 0;
}

} // namespace

class TestDicomWeb : public QObject {
    Q_OBJECT
    QTemporaryDir m_work;
    std::unique_ptr<test::OrthancPeer> m_peer;
    PacsNode m_dimse, m_web;
    PacsSettings m_settings;
    StoredSeries m_ct, m_mr;

    StoredSeries store(const Volume& v, const DicomWriteOptions& options, const char* name) {
        StoredSeries s;
        s.folder = m_work.filePath(name).toStdString();
        s.files = writeDicomSeries(v, s.folder, options);
        for (const std::string& f : s.files)
            if (!m_peer->upload(QString::fromStdString(f)))
                qFatal("Orthanc refused %s", f.c_str());
        s.studyUid = options.studyUid;
        for (const DicomRecord& r : find(m_dimse, m_settings, QueryLevel::Series,
                                         QueryFilter{"", "", options.studyUid, "", ""}))
            if (r.at("SeriesDescription") == options.description)
                s.seriesUid = r.at("SeriesInstanceUID");
        return s;
    }

    QString freshDir(const char* name) {
        const QString dir = m_work.filePath(name);
        QDir(dir).removeRecursively();
        return dir;
    }

  private slots:
    void initTestCase() {
        QVERIFY(m_work.isValid());
        m_peer = std::make_unique<test::OrthancPeer>("FOVEA", test::freePort());
        m_peer->enableDicomWeb("alice", "s3cret-of-alice");
        QString error;
        QVERIFY2(m_peer->start(&error), qPrintable(error));
        m_dimse = *parsePacsNode(m_peer->node().toStdString());
        m_web = *parsePacsNode(m_peer->webNode().toStdString());
        QVERIFY(m_web.web && m_web.path == "/dicom-web");
        writeText(m_work.filePath("password"), "s3cret-of-alice\n");
        m_web.access.user = "alice";
        m_web.access.passwordFile = m_work.filePath("password").toStdString();
        m_ct = store(test::smallPhantom(12), test::doeCtOptions(), "ct");
        m_mr = store(test::mrPhantom(8), test::roeMrOptions(), "mr");
        QVERIFY(!m_ct.seriesUid.empty() && !m_mr.seriesUid.empty());
    }

    void nodesParseAndPrint() {
        QCOMPARE(nodeName(m_web), m_peer->webNode().toStdString());
        const auto tls = parsePacsNode("dicomweb+https://pacs.example.org/wado/rs/");
        QVERIFY(tls && tls->tls && tls->port == 443 && tls->path == "/wado/rs");
        std::string why;
        QVERIFY(!parsePacsNode("dicomweb+http://alice:pw@host/dicom-web", &why));
        QVERIFY2(why.find("no user or password") != std::string::npos, why.c_str());
        QVERIFY(!parsePacsNode("dicomweb+http://host:99999/x", &why));
        QVERIFY(!parsePacsNode("dicomweb+http://ho st/x", &why));
    }

    void echoesWithTheRightCredentialsOnly() {
        echo(m_web, m_settings);
        PacsNode anonymous = m_web;
        anonymous.access = {};
        expectPacsError([&] { echo(anonymous, m_settings); }, "refused the credentials (HTTP 401)");
        PacsNode wrong = m_web;
        writeText(m_work.filePath("wrong"), "guess");
        wrong.access.passwordFile = m_work.filePath("wrong").toStdString();
        expectPacsError([&] { find(wrong, m_settings, QueryLevel::Study, {}); },
                        "check the user and the password");
        PacsNode missing = m_web;
        missing.access.passwordFile = m_work.filePath("no-such-file").toStdString();
        expectPacsError([&] { echo(missing, m_settings); }, "password file");
        PacsNode bearer = m_web; // sent, and refused: this Orthanc knows users, not tokens
        bearer.access = {};
        writeText(m_work.filePath("token"), "not-a-token-it-knows\n");
        bearer.access.tokenFile = m_work.filePath("token").toStdString();
        expectPacsError([&] { echo(bearer, m_settings); }, "check the user and the password or token file");
        bearer.access.user = "alice";
        expectPacsError([&] { echo(bearer, m_settings); }, "not both");
        PacsNode dead = m_web;
        dead.port = test::freePort();
        expectPacsError([&] { echo(dead, m_settings); }, "cannot reach");
    }

    // QIDO-RS gives the records C-FIND gives, key for key, at each level.
    void qidoAnswersAsCFindDoes() {
        const std::vector<std::pair<QueryLevel, QueryFilter>> queries{
            {QueryLevel::Patient, {}},
            {QueryLevel::Patient, QueryFilter{"", "Doe*", "", "", ""}},
            {QueryLevel::Study, {}},
            {QueryLevel::Study, QueryFilter{"", "", "", "", "20240101-20241231"}},
            {QueryLevel::Study, QueryFilter{"", "", "", "MR", ""}},
            {QueryLevel::Series, QueryFilter{"", "", m_ct.studyUid, "", ""}},
            {QueryLevel::Series, QueryFilter{"P00?", "", "", "", ""}},
        };
        for (const auto& [level, filter] : queries) {
            const auto byDimse = find(m_dimse, m_settings, level, filter);
            const auto byWeb = find(m_web, m_settings, level, filter);
            QVERIFY(!byDimse.empty());
            QCOMPARE(asSet(byWeb), asSet(byDimse));
        }
        QVERIFY(
            find(m_web, m_settings, QueryLevel::Study, QueryFilter{"X*", "", "", "", ""}).empty());
        PacsSettings capped = m_settings;
        capped.maxFindAnswers = 1;
        expectPacsError([&] { find(m_web, capped, QueryLevel::Study, {}); }, "more than 1 matches");
    }

    // WADO-RS: every file as Orthanc holds it (the files it was given),
    // byte for byte, under its SOP Instance UID, nothing half-written.
    void wadoRetrievesTheCtAndTheEnhancedMr() {
        for (const StoredSeries* s : {&m_ct, &m_mr}) {
            const QString dir = freshDir("wado");
            int calls = 0;
            const RetrieveResult r =
                getImages(m_web, m_settings, {s->studyUid, s->seriesUid, dir.toStdString()},
                          [&calls](const RetrieveProgress&) { return ++calls > 0; });
            QCOMPARE(r.received, int(s->files.size()));
            QCOMPARE(r.failed, 0);
            QCOMPARE(calls, r.received);
            QVERIFY(QDir(dir).entryList({"*.part"}, QDir::Files).isEmpty());
            std::set<QByteArray> sent, got;
            for (const std::string& f : s->files)
                sent.insert(contentOf(QString::fromStdString(f)));
            for (const std::string& f : r.files)
                got.insert(contentOf(QString::fromStdString(f)));
            QVERIFY(sent == got);
            const LoadedVolume a = loadVolume(dir),
                               b = loadVolume(QString::fromStdString(s->folder));
            QCOMPARE(test::mappedDifferences(*a.volume, *b.volume), int64_t(0));
        }
        expectPacsError(
            [&] {
                getImages(m_web, m_settings, {"1.2.3.4", "", freshDir("none").toStdString()});
            },
            "holds no such study");
        expectPacsError(
            [&] { getImages(m_web, m_settings, {"1.2/../../studies", "", freshDir("walk").toStdString()}); },
            "UIDs of digits and dots");
    }

    void aCancelledRetrieveKeepsOnlyWholeImages() {
        const QString dir = freshDir("cancelled");
        const RetrieveResult r =
            getImages(m_web, m_settings, {m_ct.studyUid, m_ct.seriesUid, dir.toStdString()},
                      [](const RetrieveProgress& p) { return p.received < 4; });
        QVERIFY(r.cancelled);
        QCOMPARE(r.received, 4);
        QCOMPARE(QDir(dir).entryList({"*.dcm"}, QDir::Files).size(), 4);
        QVERIFY(QDir(dir).entryList({"*.part"}, QDir::Files).isEmpty());
        echo(m_web, m_settings);
    }

    // STOW-RS: an export joins its study; C-FIND and QIDO-RS find it, and
    // a WADO-RS retrieve gives its pixels back exactly.
    void stowStoresAnExport() {
        SecondaryCapture capture;
        capture.sourceFile = m_ct.files.front();
        capture.derivation = "Fovea volume rendering: a DICOMweb test";
        std::vector<uint8_t> rgb(17 * 9 * 3);
        for (size_t i = 0; i < rgb.size(); ++i)
            rgb[i] = uint8_t(i * 37);
        const std::string sc = m_work.filePath("export.dcm").toStdString();
        const std::string uid = writeSecondaryCapture(capture, rgb.data(), 17, 9, sc);
        const std::string junk = m_work.filePath("junk.dcm").toStdString();
        writeText(QString::fromStdString(junk), "no DICOM here");
        const StoreResult result = storeFiles(m_web, m_settings, {junk, sc});
        QCOMPARE(result.stored, 1);
        QCOMPARE(result.failed, 1);
        QCOMPARE(result.files[1].message, std::string("stored"));
        QVERIFY(result.files[0].message.find("not a DICOM file") != std::string::npos);
        for (const PacsNode* node : {&m_dimse, &m_web}) {
            const auto series = find(*node, m_settings, QueryLevel::Series,
                                     QueryFilter{"", "", m_ct.studyUid, "OT", ""});
            QCOMPARE(series.size(), size_t(1));
            QCOMPARE(series.front().at("SeriesDescription"), std::string("Fovea rendering"));
        }
        const auto ot = find(m_web, m_settings, QueryLevel::Series,
                             QueryFilter{"", "", m_ct.studyUid, "OT", ""});
        const QString dir = freshDir("sc");
        const RetrieveResult back =
            getImages(m_web, m_settings,
                      {m_ct.studyUid, ot.front().at("SeriesInstanceUID"), dir.toStdString()});
        QCOMPARE(back.received, 1);
        QCOMPARE(QFileInfo(QString::fromStdString(back.files.front())).fileName(),
                 QString::fromStdString(uid + ".dcm"));
        DcmFileFormat file;
        QVERIFY(file.loadFile(back.files.front().c_str()).good());
        const Uint8* pixels = nullptr;
        unsigned long count = 0;
        QVERIFY(file.getDataset()->findAndGetUint8Array(DCM_PixelData, pixels, &count).good());
        QVERIFY(std::equal(rgb.begin(), rgb.end(), pixels));
        OFString patient;
        file.getDataset()->findAndGetOFString(DCM_PatientName, patient);
        QCOMPARE(std::string(patient.c_str()), std::string("Doe^Jane"));
    }

    // `fovea pacs` with a DICOMweb node: the password from its file, never in argv.
    void theCommandLineDrivesIt() {
        const QString node = m_peer->webNode();
        const QStringList signIn{"--user", "alice", "--password-file", m_work.filePath("password")};
        auto run = [](const QStringList& args) {
            return test::runFovea(QStringList{"pacs"} + args, false, 120000);
        };
        QCOMPARE(run(QStringList{"echo", node} + signIn).code, 0);
        const test::ProcessRun studies =
            run(QStringList{"find", node, "--level", "study"} + signIn);
        QCOMPARE(studies.code, 0);
        QCOMPARE(QJsonDocument::fromJson(studies.out).array().size(), 2);
        const QString dir = freshDir("cli");
        const test::ProcessRun got =
            run(QStringList{"get", node, "--study-uid", QString::fromStdString(m_mr.studyUid),
                            "--out", dir} +
                signIn);
        QCOMPARE(got.code, 0);
        QCOMPARE(QJsonDocument::fromJson(got.out).object()["received"].toInt(), 1);
        const test::ProcessRun refused = run({"echo", node});
        QCOMPARE(refused.code, 2);
        QVERIFY2(refused.err.contains("HTTP 401"), refused.err.constData());
        QCOMPARE(run(QStringList{"get", node, "--study-uid", "1.2", "--out", dir, "--move",
                                 "--port", "1"} +
                     signIn)
                     .code,
                 1);
        QCOMPARE(run({"echo", m_peer->node(), "--user", "alice"}).code,
                 1); // a DIMSE node signs in by AE title
    }

    // https: trusted with the CA file of its certificate, refused in plain
    // words with another CA or none.
    void httpsWithTheRightCaOnly() {
        QString pem, ca, otherPem, otherCa;
        QVERIFY(makeCertificate(m_work.path(), "server", &pem, &ca));
        QVERIFY(makeCertificate(m_work.path(), "other", &otherPem, &otherCa));
        test::OrthancPeer secure("FOVEA", test::freePort());
        secure.enableDicomWeb("alice", "s3cret-of-alice", pem);
        QString error;
        QVERIFY2(secure.start(&error), qPrintable(error));
        PacsNode node = *parsePacsNode(secure.webNode().toStdString());
        QVERIFY(node.tls);
        node.access = m_web.access;
        node.access.caFile = ca.toStdString();
        echo(node, m_settings);
        node.access.caFile = otherCa.toStdString();
        expectPacsError([&] { echo(node, m_settings); }, "is not trusted");
        node.access.caFile.clear();
        expectPacsError([&] { echo(node, m_settings); }, "--ca-file");
        PacsNode plain = *parsePacsNode(m_peer->webNode().toStdString());
        plain.access.caFile = ca.toStdString();
        expectPacsError([&] { echo(plain, m_settings); }, "a CA file is for https");
    }

    void cleanupTestCase() { m_peer.reset(); }
};

QTEST_GUILESS_MAIN(TestDicomWeb)
#include "tst_dicomweb.moc"
