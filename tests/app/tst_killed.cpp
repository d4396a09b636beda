// A process killed with SIGKILL in the middle of a write (issue 38, label
// faults): at five points spread over each writer's measured run (the
// volume cache build, an image save, an index re-scan) and at three points
// of a retrieve by C-GET and by WADO-RS, 21 in all, the next start trusts
// nothing partial: it renders the reference frame, finds the previous file
// or the new one whole, lists every series, retrieves every image whole,
// and leaves no part file of the dead process behind.
#include "DicomWriter.h"
#include "FoveaProcess.h"
#include "OrthancPeer.h"
#include "PacsClient.h"
#include "Phantom.h"
#include "StudyIndex.h"

#include <QCoreApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QImage>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QTest>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <functional>
#include <vector>

using namespace fovea;

namespace {

constexpr int Points = 5;

QProcessEnvironment headless(const QString& cacheHome) {
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.remove("DISPLAY");
    env.remove("WAYLAND_DISPLAY");
    env.remove("QT_QPA_PLATFORM");
    if (!cacheHome.isEmpty())
        env.insert("XDG_CACHE_HOME", cacheHome);
    return env;
}

// Runs `program` and, unless it has finished by then, SIGKILLs it after
// `delayMs`. Returns whether the kill landed (the process was still running).
bool killAfter(const QString& program, const QStringList& args, int delayMs,
               const QProcessEnvironment& env) {
    QProcess p;
    p.setProcessEnvironment(env);
    p.start(program, args);
    if (!p.waitForStarted(30000))
        return false;
    if (p.waitForFinished(delayMs))
        return false;
    const qint64 pid = p.processId();
    p.kill();
    p.waitForFinished(30000);
    if (::kill(pid_t(pid), 0) == 0)
        qWarning("%lld is still there after its SIGKILL", pid);
    return true;
}

// How long an uninterrupted run takes, and that it succeeds.
double timedRun(const QString& program, const QStringList& args, const QProcessEnvironment& env) {
    QProcess p;
    p.setProcessEnvironment(env);
    QElapsedTimer t;
    t.start();
    p.start(program, args);
    const bool ok =
        p.waitForFinished(600000) && p.exitStatus() == QProcess::NormalExit && p.exitCode() == 0;
    if (!ok)
        qWarning("%s", p.readAllStandardError().constData());
    return ok ? double(t.elapsed()) : -1;
}

QStringList partsIn(const QString& dir) {
    return QDir(dir).entryList({"*.part"}, QDir::Files | QDir::Hidden);
}

// The child: index a folder once.
int rescanChild(const QString& database, const QString& folder) {
    try {
        StudyIndex index(database);
        index.addFolder(folder);
        index.rescan(folder);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
}

// An image file as it arrived: parses, and its pixel data are whole.
bool wholeImage(const QString& path) {
    DcmFileFormat file;
    if (file.loadFile(QFile::encodeName(path).constData()).bad())
        return false;
    Uint16 rows = 0, columns = 0;
    const Uint16* pixels = nullptr;
    unsigned long count = 0;
    DcmDataset& ds = *file.getDataset();
    return ds.findAndGetUint16(DCM_Rows, rows).good() &&
           ds.findAndGetUint16(DCM_Columns, columns).good() &&
           ds.findAndGetUint16Array(DCM_PixelData, pixels, &count).good() &&
           count == static_cast<unsigned long>(rows) * columns;
}

} // namespace

class TestKilled : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;
    int m_landed = 0, m_points = 0;

    void counted(bool landed) {
        ++m_points;
        m_landed += landed ? 1 : 0;
    }

  private slots:
    // The cache build of a volume beyond the memory budget, killed: the next
    // render rebuilds (or reuses a whole file) and gives the reference frame.
    void aKilledCacheBuildIsNeverReused() {
        const QDir dir(m_dir.path());
        const QString scene = test::writeFile(
            dir, "cache.json",
            R"({"volume": "phantom:cenovix", "mode": "cpu", "viewport": [96, 64], "memory_budget_mib": 0.5})");
        const QString reference = dir.filePath("cache-reference.png");
        qputenv("XDG_CACHE_HOME", dir.filePath("cache-home").toLocal8Bit()); // for runFovea too
        const QProcessEnvironment env = headless(dir.filePath("cache-home"));
        const QString volumes = dir.filePath("cache-home/Fovea/fovea/volumes");
        const double ms = timedRun(FOVEA_BINARY, {"render", scene, "--out", reference}, env);
        QVERIFY(ms > 0);
        for (int k = 1; k <= Points; ++k) {
            QDir(volumes).removeRecursively();
            const QString out = dir.filePath(QString("cache-%1.png").arg(k));
            counted(killAfter(FOVEA_BINARY, {"render", scene, "--out", out},
                              int(ms * k / (Points + 1)), env));
            const test::ProcessRun again =
                test::runFovea({"render", scene, "--out", out, "--json"}, false);
            QVERIFY2(again.code == 0, again.err.constData());
            QCOMPARE(QImage(out), QImage(reference));
            QVERIFY2(partsIn(volumes).isEmpty(), qPrintable(partsIn(volumes).join(", ")));
            const QString use =
                QJsonDocument::fromJson(again.out).object()["volume_cache"].toString();
            QVERIFY2(use == "built" || use == "reused",
                     qPrintable(use)); // reused: the killed one had finished it
        }
        qunsetenv("XDG_CACHE_HOME");
    }

    // An image save killed: the file is the previous one or the new one,
    // whole, and the next save removes the dead writer's part.
    void aKilledSaveLeavesThePreviousFile() {
        const QDir dir(m_dir.path());
        const QString scene = test::writeFile(
            dir, "save.json",
            R"({"volume": "phantom:tiny", "mode": "cpu", "viewport": [1200, 900]})");
        const QString out = dir.filePath("save.png");
        const QProcessEnvironment env = headless({});
        const double ms = timedRun(FOVEA_BINARY, {"render", scene, "--out", out}, env);
        QVERIFY(ms > 0);
        const QImage whole(out);
        QVERIFY(!whole.isNull());
        QFile previous(out);
        QVERIFY(previous.open(QIODevice::WriteOnly));
        QImage(8, 8, QImage::Format_RGB888).save(&previous, "PNG"); // a known previous file
        previous.close();
        const QImage before(out);
        QVERIFY(QFile::copy(out, dir.filePath("save-previous.png")));
        for (int k = 1; k <= Points; ++k) {
            counted(killAfter(FOVEA_BINARY, {"render", scene, "--out", out},
                              int(ms * k / (Points + 1)), env));
            const QImage now(out);
            QVERIFY2(now == before || now == whole,
                     "the file is neither the previous one nor the new one");
            const test::ProcessRun again = test::runFovea({"render", scene, "--out", out}, false);
            QCOMPARE(again.code, 0);
            QCOMPARE(QImage(out), whole);
            QVERIFY2(QDir(dir).entryList({"save.png.*.part"}, QDir::Files).isEmpty(),
                     "a dead writer's part stayed");
            QFile::remove(out);
            QVERIFY(QFile::copy(dir.filePath("save-previous.png"), out));
        }
    }

    // A re-scan killed mid-transaction: the index opens, and the next
    // re-scan lists every series with all its images.
    void aKilledRescanLeavesAUsableIndex() {
        const QDir dir(m_dir.path());
        const QString folder = dir.filePath("index-studies");
        for (int s = 0; s < 3; ++s) {
            DicomWriteOptions options;
            options.seriesUid = QString("1.2.826.0.1.3680043.10.1038.%1").arg(s + 1).toStdString();
            options.studyUid = "1.2.826.0.1.3680043.10.1038.100";
            options.fileNamePrefix = QString("s%1").arg(s).toStdString();
            writeDicomSeries(makePhantom(PhantomSize::Cenovix),
                             QDir(folder).filePath(QString::number(s)).toStdString(), options);
        }
        const QProcessEnvironment env = headless({});
        const QString self = QCoreApplication::applicationFilePath();
        const double ms =
            timedRun(self, {"--rescan-child", dir.filePath("timing.sqlite"), folder}, env);
        QVERIFY(ms > 0);
        for (int k = 1; k <= Points; ++k) {
            const QString database = dir.filePath(QString("index-%1.sqlite").arg(k));
            counted(killAfter(self, {"--rescan-child", database, folder},
                              int(ms * k / (Points + 1)), env));
            StudyIndex index(database); // opens: no half transaction is visible
            index.addFolder(folder);
            index.rescan(folder);
            QCOMPARE(index.series().size(), size_t(3));
            for (const IndexedSeries& s : index.series())
                QCOMPARE(int64_t(s.images), makePhantom(PhantomSize::Cenovix).dims().z);
        }
    }

    // A retrieve killed (C-GET and WADO-RS): the images it left are whole,
    // and the next retrieve into the folder gets every image and leaves no
    // part file.
    void aKilledRetrieveKeepsWholeImagesOnly() {
        test::OrthancPeer peer("FOVEA", test::freePort());
        peer.enableDicomWeb();
        QString error;
        QVERIFY2(peer.start(&error), qPrintable(error));
        Volume large(Dims{512, 512, 96});
        for (int64_t i = 0; i < large.voxelCount(); ++i)
            large.data()[i] = int16_t(i % 3000 - 1000);
        DicomWriteOptions options;
        options.studyUid = "1.2.826.0.1.3680043.10.1038.200";
        const QString source = m_dir.filePath("retrieve-source");
        std::vector<std::string> files = writeDicomSeries(large, source.toStdString(), options);
        const PacsNode node = *parsePacsNode(peer.node().toStdString());
        QCOMPARE(storeFiles(node, {}, files).stored, int(files.size()));
        const QProcessEnvironment env = headless({});
        for (const QString& address : {peer.node(), peer.webNode()}) {
            const QString timing = m_dir.filePath("retrieve-timing");
            const QStringList base{"pacs", "get", address, "--study-uid",
                                   QString::fromStdString(options.studyUid)};
            const double ms = timedRun(FOVEA_BINARY, base + QStringList{"--out", timing}, env);
            QVERIFY(ms > 0);
            for (int k = 1; k <= 3; ++k) {
                const QString out = m_dir.filePath(
                    QString("retrieve-%1-%2").arg(address.startsWith("dicomweb")).arg(k));
                counted(killAfter(FOVEA_BINARY, base + QStringList{"--out", out}, int(ms * k / 4),
                                  env));
                for (const QString& f : QDir(out).entryList({"*.dcm"}, QDir::Files))
                    QVERIFY2(wholeImage(QDir(out).filePath(f)), qPrintable(f));
                const test::ProcessRun again =
                    test::runFovea(base + QStringList{"--out", out}, false, 120000);
                QVERIFY2(again.code == 0, again.err.constData());
                QCOMPARE(int(QDir(out).entryList({"*.dcm"}, QDir::Files).size()),
                         int(files.size()));
                QVERIFY2(partsIn(out).isEmpty(), qPrintable(partsIn(out).join(", ")));
            }
        }
    }

    void cleanupTestCase() {
        qInfo("%d of %d kills landed while the writer ran (the others found it finished: still "
              "checked)",
              m_landed, m_points);
        QVERIFY(m_points >= 21);
    }
};

int main(int argc, char** argv) {
    if (argc == 4 && std::strcmp(argv[1], "--rescan-child") == 0) {
        QCoreApplication app(argc, argv);
        return rescanChild(QString::fromLocal8Bit(argv[2]), QString::fromLocal8Bit(argv[3]));
    }
    QCoreApplication app(argc, argv);
    TestKilled test;
    return QTest::qExec(&test, argc, argv);
}
#include "tst_killed.moc"
