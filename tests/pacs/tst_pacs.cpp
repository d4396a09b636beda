// Fovea's DICOM network client against a real Orthanc on 127.0.0.1:
// C-ECHO, C-FIND at each level with filters, C-GET and C-MOVE of a CT and
// an Enhanced MR series (voxel for voxel what the files on disk load as),
// a cancelled and a cut-off retrieve, refusals; and `fovea pacs` as a
// script drives it.
#include "DicomTestUtil.h"
#include "DicomWriter.h"
#include "FoveaProcess.h"
#include "OrthancPeer.h"
#include "PacsClient.h"
#include "SecondaryCapture.h"
#include "StorageReceiver.h"
#include "StudyTestData.h"
#include "VolumeLoader.h"

#include <QCoreApplication>
#include <QDir>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QFile>
#include <QTest>
#include <functional>
#include <sys/stat.h>
#include <set>

using namespace fovea;

namespace {

struct StoredSeries {
    std::string studyUid, seriesUid, folder;
    size_t files = 0;
};

std::set<std::string> valuesOf(const std::vector<DicomRecord>& records,
                               const std::string& keyword) {
    std::set<std::string> out;
    for (const DicomRecord& r : records)
        out.insert(r.at(keyword));
    return out;
}

// No temporary name is left behind, and every image loads whole.
void checkOnlyWholeImages(const QString& dir, int expected) {
    const QStringList parts = QDir(dir).entryList({"*.part"}, QDir::Files);
    QVERIFY2(parts.isEmpty(), qPrintable(parts.join(", ")));
    QCOMPARE(int(QDir(dir).entryList({"*.dcm"}, QDir::Files).size()), expected);
}

void checkSameVolume(const QString& retrieved, const std::string& original) {
    const LoadedVolume a = loadVolume(retrieved), b = loadVolume(QString::fromStdString(original));
    QCOMPARE(a.volume->dims(), b.volume->dims());
    QVERIFY(test::near(a.volume->spacing, b.volume->spacing) &&
            test::near(a.volume->origin, b.volume->origin));
    QVERIFY(test::nearMatrix(a.volume->direction, b.volume->direction));
    QCOMPARE(test::mappedDifferences(*a.volume, *b.volume), int64_t(0));
    QCOMPARE(a.seriesUid, b.seriesUid);
}

// `call` throws PacsError whose message says `because`.
void expectPacsError(const std::function<void()>& call, const char* because) {
    try {
        call();
        QFAIL(qPrintable(QString("no error, expected one saying '%1'").arg(because)));
    } catch (const PacsError& e) {
        QVERIFY2(QString(e.what()).contains(because), e.what());
    }
}

} // namespace

class TestPacs : public QObject {
    Q_OBJECT
    QTemporaryDir m_work;
    const uint16_t m_movePort = test::freePort();
    std::unique_ptr<test::OrthancPeer> m_peer;
    PacsNode m_node;
    PacsSettings m_settings;
    StoredSeries m_ct, m_arterial, m_mr, m_large;

    StoredSeries store(const Volume& v, const DicomWriteOptions& options, const char* name) {
        StoredSeries s;
        s.folder = m_work.filePath(name).toStdString();
        const auto files = writeDicomSeries(v, s.folder, options);
        for (const std::string& f : files)
            if (!m_peer->upload(QString::fromStdString(f)))
                qFatal("Orthanc refused %s", f.c_str());
        s.files = files.size();
        s.studyUid = options.studyUid;
        const std::vector<DicomRecord> series = find(m_node, m_settings, QueryLevel::Series,
                                                     QueryFilter{"", "", options.studyUid, "", ""});
        for (const DicomRecord& r : series)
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
        QVERIFY(m_work.isValid() && m_movePort != 0);
        m_peer = std::make_unique<test::OrthancPeer>("FOVEA", m_movePort);
        QString error;
        QVERIFY2(m_peer->start(&error), qPrintable(error));
        m_node = *parsePacsNode(m_peer->node().toStdString());

        DicomWriteOptions ct = test::doeCtOptions();
        m_ct = store(test::smallPhantom(24), ct, "ct");
        ct.description = "CT arterial";
        ct.seriesNumber = 2;
        ct.fileNamePrefix = "art";
        m_arterial = store(test::smallPhantom(8), ct, "arterial");

        const DicomWriteOptions mr = test::roeMrOptions();
        m_mr = store(test::mrPhantom(16), mr, "mr");
        QVERIFY(!m_ct.seriesUid.empty() && !m_arterial.seriesUid.empty() &&
                !m_mr.seriesUid.empty());
    }

    void echoes() { echo(m_node, m_settings); }

    void aWrongCalledAeTitleIsRefused() {
        PacsNode wrong = m_node;
        wrong.aeTitle = "NOT-ORTHANC";
        expectPacsError([&] { echo(wrong, m_settings); }, "rejected the association");
    }

    void aClosedPortIsUnreachable() {
        PacsNode closed = m_node;
        closed.port = test::freePort();
        expectPacsError([&] { echo(closed, m_settings); }, "cannot reach");
    }

    void findsPatients() {
        const auto all = find(m_node, m_settings, QueryLevel::Patient, {});
        QCOMPARE(valuesOf(all, "PatientID"), (std::set<std::string>{"P001", "P002"}));
        const auto doe =
            find(m_node, m_settings, QueryLevel::Patient, QueryFilter{"", "Doe*", "", "", ""});
        QCOMPARE(doe.size(), size_t(1));
        QCOMPARE(doe[0].at("PatientName"), std::string("Doe^Jane"));
        QCOMPARE(doe[0].at("PatientBirthDate"), std::string("19700101"));
        QVERIFY(find(m_node, m_settings, QueryLevel::Patient, QueryFilter{"P00?", "", "", "", ""})
                    .size() == 2);
        QVERIFY(find(m_node, m_settings, QueryLevel::Patient, QueryFilter{"X*", "", "", "", ""})
                    .empty());
    }

    void findsStudiesByDateAndModality() {
        auto studies = [this](const QueryFilter& f) {
            return valuesOf(find(m_node, m_settings, QueryLevel::Study, f), "StudyInstanceUID");
        };
        QCOMPARE(studies({}), (std::set<std::string>{m_ct.studyUid, m_mr.studyUid}));
        QCOMPARE(studies(QueryFilter{"", "", "", "", "20240101-20241231"}),
                 std::set<std::string>{m_ct.studyUid});
        QCOMPARE(studies(QueryFilter{"", "", "", "", "-20231231"}),
                 std::set<std::string>{m_mr.studyUid});
        QCOMPARE(studies(QueryFilter{"", "", "", "", "20231102"}),
                 std::set<std::string>{m_mr.studyUid});
        QCOMPARE(studies(QueryFilter{"", "", "", "MR", ""}), std::set<std::string>{m_mr.studyUid});
        QVERIFY(studies(QueryFilter{"", "", "", "", "20250101-"}).empty());
        const auto ct =
            find(m_node, m_settings, QueryLevel::Study, QueryFilter{"P001", "", "", "", ""});
        QCOMPARE(ct.size(), size_t(1));
        QCOMPARE(ct[0].at("StudyDescription"), std::string("CT abdomen"));
        QCOMPARE(ct[0].at("NumberOfStudyRelatedSeries"), std::string("2"));
    }

    void findsSeriesOfAStudy() {
        const auto ct = find(m_node, m_settings, QueryLevel::Series,
                             QueryFilter{"", "", m_ct.studyUid, "", ""});
        QCOMPARE(valuesOf(ct, "SeriesInstanceUID"),
                 (std::set<std::string>{m_ct.seriesUid, m_arterial.seriesUid}));
        for (const DicomRecord& r : ct) {
            QCOMPARE(r.at("Modality"), std::string("CT"));
            const size_t expected =
                r.at("SeriesInstanceUID") == m_ct.seriesUid ? m_ct.files : m_arterial.files;
            QCOMPARE(r.at("NumberOfSeriesRelatedInstances"), std::to_string(expected));
        }
        QVERIFY(find(m_node, m_settings, QueryLevel::Series,
                     QueryFilter{"", "", m_ct.studyUid, "MR", ""})
                    .empty());
        const auto mr = find(m_node, m_settings, QueryLevel::Series,
                             QueryFilter{"", "", m_mr.studyUid, "", ""});
        QCOMPARE(mr.size(), size_t(1));
        QCOMPARE(mr[0].at("SeriesDescription"), std::string("MR enhanced"));
    }

    // A peer's answers are capped: past the limit the query stops with a reason.
    void tooManyMatchesStopTheQuery() {
        PacsSettings capped = m_settings;
        capped.maxFindAnswers = 1;
        expectPacsError([&] { find(m_node, capped, QueryLevel::Patient, {}); },
                        "more than 1 matches");
        capped.maxFindAnswers = 2;
        QCOMPARE(find(m_node, capped, QueryLevel::Patient, {}).size(), size_t(2));
        echo(m_node, m_settings); // the peer is fine after the abort
    }

    void aHostileKeyIsRefusedBeforeTheNetwork() {
        QVERIFY_THROWS_EXCEPTION(PacsError, find(m_node, m_settings, QueryLevel::Study,
                                                 QueryFilter{"a\\b", "", "", "", ""}));
        QVERIFY_THROWS_EXCEPTION(PacsError, find(m_node, m_settings, QueryLevel::Study,
                                                 QueryFilter{"", "", "", "", "2024-01-01"}));
    }

    void getRetrievesTheCtAndTheEnhancedMr() {
        for (const StoredSeries* s : {&m_ct, &m_mr}) {
            const QString dir = freshDir("get");
            int calls = 0;
            const RetrieveResult r =
                getImages(m_node, m_settings, {s->studyUid, s->seriesUid, dir.toStdString()},
                          [&calls](const RetrieveProgress&) { return ++calls > 0; });
            QCOMPARE(r.received, int(s->files));
            QCOMPARE(r.failed, 0);
            QVERIFY(!r.cancelled && calls >= r.received);
            checkOnlyWholeImages(dir, int(s->files));
            checkSameVolume(dir, s->folder);
        }
    }

    void moveRetrievesToFoveasOwnScp() {
        for (const StoredSeries* s : {&m_ct, &m_mr}) {
            const QString dir = freshDir("move");
            RetrieveResult r;
            try {
                r = moveImages(m_node, m_settings, {s->studyUid, s->seriesUid, dir.toStdString()},
                               m_movePort);
            } catch (const PacsError& e) {
                QFAIL(e.what());
            }
            QCOMPARE(r.received, int(s->files));
            QCOMPARE(r.failed, 0);
            checkOnlyWholeImages(dir, int(s->files));
            checkSameVolume(dir, s->folder);
        }
    }

    void aMoveToAnUnknownDestinationIsRefused() {
        PacsSettings stranger = m_settings;
        stranger.callingAeTitle = "STRANGER";
        try {
            moveImages(m_node, stranger,
                       {m_ct.studyUid, m_ct.seriesUid, freshDir("stranger").toStdString()},
                       test::freePort());
            QFAIL("a C-MOVE to an unknown AE succeeded");
        } catch (const PacsError& e) {
            QVERIFY2(QString(e.what()).contains("refused the C-MOVE") ||
                         QString(e.what()).contains("rejected"),
                     e.what());
        }
    }

    void aCancelledGetKeepsWhatArrived() {
        const QString dir = freshDir("cancelled");
        const RetrieveResult r =
            getImages(m_node, m_settings, {m_ct.studyUid, m_ct.seriesUid, dir.toStdString()},
                      [](const RetrieveProgress& p) { return p.received < 5; });
        QVERIFY(r.cancelled);
        QCOMPARE(r.received, 5);
        checkOnlyWholeImages(dir, 5);
        echo(m_node, m_settings); // the peer is fine after the abort
    }

    void theCommandLineDrivesIt() {
        const QString node = m_peer->node();
        auto run = [](const QStringList& args) {
            return test::runFovea(QStringList{"pacs"} + args, false, 120000);
        };
        const test::ProcessRun echoed = run({"echo", node});
        QCOMPARE(echoed.code, 0);
        QVERIFY(echoed.out.contains("\"echo\":\"ok\""));
        const test::ProcessRun series = run({"find", node, "--level", "series", "--study-uid",
                                             QString::fromStdString(m_ct.studyUid)});
        QCOMPARE(series.code, 0);
        QCOMPARE(QJsonDocument::fromJson(series.out).array().size(), 2);
        const test::ProcessRun studies =
            run({"find", node, "--level", "study", "--date", "20240101-20241231"});
        QCOMPARE(QJsonDocument::fromJson(studies.out).array().size(), 1);
        const QString dir = freshDir("cli");
        const test::ProcessRun moved =
            run({"get", node, "--study-uid", QString::fromStdString(m_mr.studyUid), "--out", dir,
                 "--move", "--port", QString::number(test::freePort()), "--aet", "FOVEA"});
        // Orthanc sends to FOVEA at the port it knows, not at a random one: refused, with the
        // reason.
        QCOMPARE(moved.code, 2);
        QVERIFY2(moved.err.contains("C-MOVE"), moved.err.constData());
        const test::ProcessRun got =
            run({"get", node, "--study-uid", QString::fromStdString(m_mr.studyUid), "--out", dir});
        QCOMPARE(got.code, 0);
        QCOMPARE(QJsonDocument::fromJson(got.out).object()["received"].toInt(), 1);
        QCOMPARE(run({"echo", "NOPE@127.0.0.1:" + QString::number(m_node.port)}).code, 2);
        QCOMPARE(run({"echo", "ORTHANC@127.0.0.1:" + QString::number(test::freePort())}).code, 2);
        QCOMPARE(run({"echo", "not-a-node"}).code, 1);
        QCOMPARE(run({"find", node, "--level", "image"}).code, 1);
        QCOMPARE(run({"frobnicate", node}).code, 1);
    }

    // An export goes into its study on the PACS: the capture of a CT image
    // is stored beside the CT's series; a file that is not DICOM is one
    // failure in words and the others go on; `fovea pacs store` does the same.
    void storesAnExportIntoItsStudy() {
        const QString ctFile = QDir(QString::fromStdString(m_ct.folder)).entryInfoList({"*.dcm"}, QDir::Files).first().filePath();
        SecondaryCapture capture;
        capture.sourceFile = ctFile.toStdString();
        capture.derivation = "Fovea volume rendering: a test";
        std::vector<uint8_t> rgb(16 * 8 * 3, 200);
        const std::string sc = m_work.filePath("export.dcm").toStdString();
        writeSecondaryCapture(capture, rgb.data(), 16, 8, sc);
        const std::string junk = m_work.filePath("junk.dcm").toStdString();
        QFile f(QString::fromStdString(junk));
        QVERIFY(f.open(QIODevice::WriteOnly) && f.write("no DICOM here") > 0);
        f.close();
        const QString fifo = m_work.filePath("fifo.dcm");
        QCOMPARE(mkfifo(QFile::encodeName(fifo).constData(), 0600), 0);
        const StoreResult refused = storeFiles(m_node, m_settings, {fifo.toStdString()}); // and no hang
        QCOMPARE(refused.failed, 1);
        QVERIFY2(refused.files[0].message.find("not a regular file") != std::string::npos,
                 refused.files[0].message.c_str());
        std::vector<StoreProgress> seen;
        const StoreResult result = storeFiles(m_node, m_settings, {junk, sc}, [&seen](const StoreProgress& p) {
            seen.push_back(p);
            return true;
        });
        QCOMPARE(result.stored, 1);
        QCOMPARE(result.failed, 1);
        QCOMPARE(result.files.size(), size_t(2));
        QVERIFY2(result.files[0].message.find("not a DICOM file") != std::string::npos, result.files[0].message.c_str());
        QCOMPARE(result.files[1].message, std::string("stored"));
        QCOMPARE(seen.size(), size_t(2));
        QCOMPARE(seen.back().total, 2);
        const std::vector<DicomRecord> series =
            find(m_node, m_settings, QueryLevel::Series, QueryFilter{"", "", m_ct.studyUid, "", ""});
        QCOMPARE(series.size(), size_t(3)); // the two CT series and the capture
        QCOMPARE(valuesOf(series, "Modality").count("OT"), size_t(1));

        capture.seriesUid = ""; // another capture, by the command line
        const std::string second = m_work.filePath("export2.dcm").toStdString();
        writeSecondaryCapture(capture, rgb.data(), 16, 8, second);
        const test::ProcessRun stored =
            test::runFovea({"pacs", "store", m_peer->node(), QString::fromStdString(second)}, false, 120000);
        QCOMPARE(stored.code, 0);
        QCOMPARE(QJsonDocument::fromJson(stored.out).object()["stored"].toInt(), 1);
        const test::ProcessRun partly = test::runFovea(
            {"pacs", "store", m_peer->node(), QString::fromStdString(junk), QString::fromStdString(second)}, false, 120000);
        QCOMPARE(partly.code, 2); // one file was not stored: said on stderr, in the JSON too
        QVERIFY2(partly.err.contains("junk.dcm: not a DICOM file"), partly.err.constData());
        QCOMPARE(test::runFovea({"pacs", "store", m_peer->node()}, false, 120000).code, 1);
        // The study's series as the command line counts them stay right for the tests after.
        const std::vector<DicomRecord> after =
            find(m_node, m_settings, QueryLevel::Series, QueryFilter{"", "", m_ct.studyUid, "", ""});
        QCOMPARE(after.size(), size_t(4));
    }

    // Fovea's storage SCP lets in only associations that call its own AE
    // title, from the PACS it asked when one is named, and only images that
    // fit the retrieve's limit and leave the disk's reserve; each refusal
    // is said in words.
    void theReceiverLetsInOnlyWhatItAskedFor() {
        const std::vector<std::string> ct = [this] {
            std::vector<std::string> files;
            for (const QFileInfo& f : QDir(QString::fromStdString(m_ct.folder)).entryInfoList({"*.dcm"}, QDir::Files))
                files.push_back(f.filePath().toStdString());
            return files;
        }();
        const uint16_t port = test::freePort();
        const QString dir = freshDir("receiver");
        QDir().mkpath(dir);
        {
            StorageReceiver receiver("FOVEA", port, dir.toStdString());
            receiver.start();
            const PacsNode wrongTitle = *parsePacsNode("NOT-FOVEA@127.0.0.1:" + std::to_string(port));
            expectPacsError([&] { storeFiles(wrongTitle, m_settings, {ct.front()}); }, "rejected the association");
            QVERIFY2(receiver.refusal().find("called 'NOT-FOVEA'") != std::string::npos, receiver.refusal().c_str());
            const PacsNode fovea = *parsePacsNode("FOVEA@127.0.0.1:" + std::to_string(port));
            QCOMPARE(storeFiles(fovea, m_settings, {ct.front()}).stored, 1);
            receiver.finish();
            QCOMPARE(receiver.received(), 1);
        }
        {
            ReceiverLimits elsewhere;
            elsewhere.peerHost = "192.0.2.1"; // TEST-NET-1: never this machine
            StorageReceiver receiver("FOVEA", port, dir.toStdString(), elsewhere);
            receiver.start();
            const PacsNode fovea = *parsePacsNode("FOVEA@127.0.0.1:" + std::to_string(port));
            expectPacsError([&] { storeFiles(fovea, m_settings, {ct.front()}); }, "rejected the association");
            QVERIFY2(receiver.refusal().find("not from the PACS asked (192.0.2.1)") != std::string::npos,
                     receiver.refusal().c_str());
        }
        {
            ReceiverLimits small;
            small.maxBytes = QFileInfo(QString::fromStdString(ct.front())).size() * 3 / 2; // one and a half images
            const QString limited = freshDir("receiver-limited");
            QDir().mkpath(limited);
            StorageReceiver receiver("FOVEA", port, limited.toStdString(), small);
            receiver.start();
            const PacsNode fovea = *parsePacsNode("FOVEA@127.0.0.1:" + std::to_string(port));
            const std::vector<std::string> three(ct.begin(), ct.begin() + 3);
            const StoreResult r = storeFiles(fovea, m_settings, three);
            receiver.finish();
            QCOMPARE(r.stored, 1);
            QCOMPARE(r.failed, 2);
            QCOMPARE(receiver.received(), 1);
            QVERIFY2(receiver.refusal().find("the limit of one retrieve") != std::string::npos, receiver.refusal().c_str());
            QVERIFY(QDir(limited).entryList({"*.part"}, QDir::Files).isEmpty());
        }
    }

    // Last: the peer dies early in a C-GET of a series too large to sit in
    // the socket buffers. What arrived stays, whole, and the error says how
    // far it got.
    void aPeerKilledMidTransferLeavesWholeImages() {
        // 24 MiB in a study of its own (stored only now, so the queries
        // above see just their series): more than loopback's socket buffers
        // hold, so a peer killed early cannot have sent it all already.
        Volume large(Dims{512, 512, 48});
        for (int64_t i = 0; i < large.voxelCount(); ++i)
            large.data()[i] = int16_t(i % 2000 - 1000);
        DicomWriteOptions big = test::doeCtOptions();
        big.studyUid = "1.2.826.0.1.3680043.10.1000.3";
        big.description = "CT large";
        m_large = store(large, big, "large");
        QVERIFY(!m_large.seriesUid.empty());
        const QString dir = freshDir("killed");
        int arrived = 0;
        try {
            getImages(m_node, m_settings, {m_large.studyUid, m_large.seriesUid, dir.toStdString()},
                      [this, &arrived](const RetrieveProgress& p) {
                          arrived = p.received;
                          if (p.received == 2)
                              m_peer->kill();
                          return true;
                      });
            QFAIL("the retrieve went on without its peer");
        } catch (const PacsError& e) {
            QVERIFY2(QString(e.what()).contains("stopped after"), e.what());
        }
        QVERIFY2(arrived >= 2 && arrived < int(m_large.files),
                 qPrintable(QString::number(arrived)));
        checkOnlyWholeImages(dir, arrived);
    }

    void cleanupTestCase() { m_peer.reset(); }
};

QTEST_GUILESS_MAIN(TestPacs)
#include "tst_pacs.moc"
