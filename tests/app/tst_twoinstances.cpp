// Two Fovea processes at once (issue 38, label faults): they share the
// study index and the volume cache, each sees the other's finished work and
// neither corrupts it. The processes are real: `fovea render` for the
// cache, and this test's own executable in a child mode for the index.
#include "DicomWriter.h"
#include "FoveaProcess.h"
#include "Phantom.h"
#include "StudyIndex.h"

#include <QCoreApplication>
#include <QDir>
#include <QImage>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QTest>
#include <cstdio>
#include <cstring>
#include <vector>

using namespace fovea;

namespace {

constexpr int Rounds = 6;

// The child: re-scan the shared folder and its own, dropping and adding its
// own each round so that every round writes to the index.
int rescanChild(const QString& database, const QString& shared, const QString& own) {
    try {
        StudyIndex index(database);
        index.addFolder(shared);
        for (int i = 0; i < Rounds; ++i) {
            index.addFolder(own);
            index.rescan(shared);
            index.rescan(own);
            if (i + 1 < Rounds)
                index.removeFolder(own);
        }
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
}

void writeSeries(const QString& folder, const char* seriesUid, const char* studyUid) {
    DicomWriteOptions options;
    options.seriesUid = seriesUid;
    options.studyUid = studyUid;
    writeDicomSeries(makePhantom(PhantomSize::Tiny), folder.toStdString(), options);
}

} // namespace

class TestTwoInstances : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;

  private slots:
    void twoProcessesRescanOneIndex() {
        const QDir dir(m_dir.path());
        writeSeries(dir.filePath("shared"), "1.2.826.0.1.3680043.10.1039.1",
                    "1.2.826.0.1.3680043.10.1039.10");
        writeSeries(dir.filePath("a"), "1.2.826.0.1.3680043.10.1039.2",
                    "1.2.826.0.1.3680043.10.1039.20");
        writeSeries(dir.filePath("b"), "1.2.826.0.1.3680043.10.1039.3",
                    "1.2.826.0.1.3680043.10.1039.30");
        const QString database = dir.filePath("studies.sqlite");
        std::vector<std::unique_ptr<QProcess>> children;
        for (const char* own : {"a", "b"}) {
            auto p = std::make_unique<QProcess>();
            p->start(QCoreApplication::applicationFilePath(),
                     {"--rescan-child", database, dir.filePath("shared"), dir.filePath(own)});
            children.push_back(std::move(p));
        }
        for (auto& p : children) {
            QVERIFY(p->waitForFinished(120000));
            QVERIFY2(p->exitStatus() == QProcess::NormalExit && p->exitCode() == 0,
                     p->readAllStandardError().constData()); // never "database is locked"
        }
        StudyIndex index(database);
        QCOMPARE(index.folders().size(), 3);
        QCOMPARE(index.series().size(), size_t(3)); // each child's and the shared one, once
        for (const IndexedSeries& s : index.series())
            QCOMPARE(int64_t(s.images), makePhantom(PhantomSize::Tiny).dims().z);
    }

    // Three renders of one volume beyond the memory budget at once: each
    // builds or reuses the cache file and gets the same frame; afterwards one
    // file is in the cache, no part file, and the next render reuses it.
    void threeProcessesShareOneCachedVolume() {
        const QDir dir(m_dir.path());
        qputenv("XDG_CACHE_HOME", dir.filePath("cache").toLocal8Bit());
        const QString scene = test::writeFile(
            dir, "scene.json",
            R"({"volume": "phantom:tiny", "mode": "cpu", "viewport": [96, 64], "memory_budget_mib": 0.25})");
        std::vector<std::unique_ptr<QProcess>> renders;
        for (int i = 0; i < 3; ++i) {
            auto p = std::make_unique<QProcess>();
            QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
            env.remove("DISPLAY");
            p->setProcessEnvironment(env);
            p->start(FOVEA_BINARY, {"render", scene, "--out",
                                    dir.filePath(QString("frame%1.png").arg(i)), "--json"});
            renders.push_back(std::move(p));
        }
        QStringList uses;
        for (auto& p : renders) {
            QVERIFY(p->waitForFinished(300000));
            QVERIFY2(p->exitStatus() == QProcess::NormalExit && p->exitCode() == 0,
                     p->readAllStandardError().constData());
            uses << QJsonDocument::fromJson(p->readAllStandardOutput())
                        .object()["volume_cache"]
                        .toString();
        }
        qInfo("the three renders' cache use: %s", qPrintable(uses.join(", ")));
        for (const QString& use : uses)
            QVERIFY2(use == "built" || use == "reused", qPrintable(uses.join(',')));
        const QImage first(dir.filePath("frame0.png"));
        QVERIFY(!first.isNull());
        for (int i = 1; i < 3; ++i)
            QCOMPARE(QImage(dir.filePath(QString("frame%1.png").arg(i))), first);
        const QDir cache(dir.filePath("cache/Fovea/fovea/volumes"));
        QCOMPARE(cache.entryList({"*.fvb"}, QDir::Files).size(), 1);
        QCOMPARE(cache.entryList({"*.part"}, QDir::Files | QDir::Hidden).size(), 0);
        const test::ProcessRun again =
            test::runFovea({"render", scene, "--out", dir.filePath("again.png"), "--json"}, false);
        QCOMPARE(again.code, 0);
        QCOMPARE(QJsonDocument::fromJson(again.out).object()["volume_cache"].toString(),
                 QString("reused"));
        QCOMPARE(QImage(dir.filePath("again.png")), first);
    }
};

int main(int argc, char** argv) {
    if (argc == 5 && std::strcmp(argv[1], "--rescan-child") == 0) {
        QCoreApplication app(argc, argv);
        return rescanChild(QString::fromLocal8Bit(argv[2]), QString::fromLocal8Bit(argv[3]),
                           QString::fromLocal8Bit(argv[4]));
    }
    QCoreApplication app(argc, argv);
    TestTwoInstances test;
    return QTest::qExec(&test, argc, argv);
}
#include "tst_twoinstances.moc"
