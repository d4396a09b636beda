// The gaze plugins as the program sees them: found by the loader, loaded,
// creating sources for SOURCE strings, and a GazeSession end to end.
#include "GazePluginLoader.h"
#include "GazeSession.h"
#include "GazeSource.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QGuiApplication>
#include <QTemporaryDir>
#include <QTest>

#include <memory>

using namespace fovea;

namespace {

constexpr int Patience = 20000; // ms; generous for a loaded machine

} // namespace

class TestGazePlugins : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;

    QString write(const char* name, const QByteArray& text) {
        QFile f(m_dir.filePath(name));
        if (!f.open(QIODevice::WriteOnly))
            return {};
        f.write(text);
        return f.fileName();
    }

  private slots:
    void init() { qunsetenv("FOVEA_PLUGIN_PATH"); }

    void findsAllThree() {
        GazePluginLoader loader;
        QCOMPARE(loader.schemes(), (QStringList{"mouse", "opengaze", "replay"}));
        for (const GazePluginLoader::Plugin& p : loader.plugins()) {
            QVERIFY2(QFileInfo(p.file).absolutePath() == QDir::cleanPath(FOVEA_BUILD_PLUGIN_DIR),
                     qPrintable(p.file));
            QVERIFY(!p.description.isEmpty());
        }
        QVERIFY(GazePluginLoader::searchPaths().contains(QDir::cleanPath(FOVEA_BUILD_PLUGIN_DIR)));
    }

    void schemesAreTheTextBeforeTheColon() {
        QCOMPARE(GazePluginLoader::schemeOf("mouse"), QString("mouse"));
        QCOMPARE(GazePluginLoader::schemeOf("replay:/tmp/a:b.csv"), QString("replay"));
        QCOMPARE(GazePluginLoader::schemeOf("OpenGaze://h:1"), QString("opengaze"));
    }

    void createsASourceForEachScheme_data() {
        QTest::addColumn<QString>("source");
        QTest::newRow("mouse") << "mouse";
        QTest::newRow("replay") << "replay:/no/such/file.csv";
        QTest::newRow("opengaze") << "opengaze://127.0.0.1:4242";
        QTest::newRow("opengaze default port") << "opengaze://localhost";
    }
    void createsASourceForEachScheme() {
        QFETCH(QString, source);
        GazePluginLoader loader;
        QString error;
        std::unique_ptr<GazeSource> created(loader.create(source, nullptr, &error));
        QVERIFY2(created, qPrintable(error));
        // One meta-object across the plugin boundary (the shared interface library).
        QCOMPARE(qobject_cast<GazeSource*>(created.get()), created.get());
        QCOMPARE(created->state(), GazeSource::State::Closed);
    }

    void badSourceStringsSayWhy_data() {
        QTest::addColumn<QString>("source");
        QTest::addColumn<QString>("expected");
        QTest::newRow("unknown scheme") << "tobii://x" << "unknown gaze source 'tobii://x' (available: mouse, opengaze, replay)";
        QTest::newRow("empty") << "" << "unknown gaze source";
        QTest::newRow("replay without file") << "replay:" << "replay:FILE.csv";
        QTest::newRow("opengaze without host") << "opengaze://" << "opengaze://HOST:PORT";
        QTest::newRow("opengaze port 0") << "opengaze://127.0.0.1:0" << "opengaze://HOST:PORT";
        QTest::newRow("opengaze bad port") << "opengaze://127.0.0.1:99999" << "opengaze://HOST:PORT";
        QTest::newRow("opengaze path") << "opengaze://127.0.0.1:4242/x" << "opengaze://HOST:PORT";
        QTest::newRow("mouse with argument") << "mouse:2" << "no arguments";
    }
    void badSourceStringsSayWhy() {
        QFETCH(QString, source);
        QFETCH(QString, expected);
        GazePluginLoader loader;
        QString error;
        QVERIFY(!loader.create(source, nullptr, &error));
        QVERIFY2(error.contains(expected), qPrintable(error));
    }

    void thePluginPathComesFirst() {
        const QString dir = m_dir.filePath("plugins");
        QVERIFY(QDir().mkpath(dir));
        GazePluginLoader original;
        QString replayFile;
        for (const GazePluginLoader::Plugin& p : original.plugins())
            if (p.schemes.contains("replay"))
                replayFile = p.file;
        const QString copy = dir + "/" + QFileInfo(replayFile).fileName();
        QVERIFY(QFile::copy(replayFile, copy));
        QFile(dir + "/libnot_a_plugin.so").open(QIODevice::WriteOnly); // ignored, not a crash
        qputenv("FOVEA_PLUGIN_PATH", dir.toLocal8Bit());
        QCOMPARE(GazePluginLoader::searchPaths().first(), QDir::cleanPath(dir));
        GazePluginLoader loader;
        QCOMPARE(loader.schemes(), (QStringList{"mouse", "opengaze", "replay"}));
        for (const GazePluginLoader::Plugin& p : loader.plugins())
            if (p.schemes.contains("replay"))
                QCOMPARE(p.file, copy);
    }

    void theMouseFollowsThePointer() {
        // Under the offscreen platform there is a screen and a pointer.
        GazePluginLoader loader;
        QString error;
        std::unique_ptr<GazeSource> mouse(loader.create("mouse", nullptr, &error));
        QVERIFY2(mouse, qPrintable(error));
        QList<GazeSample> samples;
        connect(mouse.get(), &GazeSource::sampleReady, this, [&](const GazeSample& s) { samples << s; });
        QVERIFY2(mouse->open(), qPrintable(mouse->errorString()));
        QCOMPARE(mouse->state(), GazeSource::State::Connected);
        QTRY_VERIFY_WITH_TIMEOUT(samples.size() >= 3, Patience);
        for (const GazeSample& s : samples)
            if (s.valid)
                QVERIFY(s.x >= 0 && s.x <= 1 && s.y >= 0 && s.y <= 1);
        QVERIFY(samples.first().t <= samples.last().t);
        mouse->close();
    }

    void aSessionSmoothesAReplay() {
        const QString csv = write("session.csv", "t,x,y,valid\n0,0.2,0.2,1\n0.02,0.2,0.2,1\n"
                                                 "0.04,0.9,0.9,0\n0.06,0.2,0.2,1\n");
        GazeSession session;
        QList<GazeSample> points;
        QList<GazeSource::State> states;
        connect(&session, &GazeSession::pointReady, this, [&](const GazeSample& s) { points << s; });
        connect(&session, &GazeSession::stateChanged, this, [&](GazeSource::State s) { states << s; });
        QVERIFY2(session.start("replay:" + csv), qPrintable(session.errorString()));
        QVERIFY(session.hasConnected());
        QTRY_VERIFY_WITH_TIMEOUT(states.contains(GazeSource::State::Finished), Patience);
        QCOMPARE(points.size(), 4);
        QVERIFY(!points[2].valid); // the invalid row holds the point
        QCOMPARE(points[2].x, points[1].x);
        QCOMPARE(points[3].x, 0.2);
        QCOMPARE(session.lastPoint().x, 0.2);
        session.stop();
        QCOMPARE(session.state(), GazeSource::State::Closed);
    }

    void aSessionThatCannotOpenSaysWhy() {
        GazeSession session;
        QVERIFY(!session.start("replay:" + m_dir.filePath("missing.csv")));
        QVERIFY2(session.errorString().contains("missing.csv"), qPrintable(session.errorString()));
        QVERIFY(!session.hasConnected());
        QVERIFY(!session.source());
        QVERIFY(!session.start("tobii"));
        QVERIFY(session.errorString().contains("unknown gaze source"));
    }

    void smoothingIsASetting() {
        GazeSession session;
        QCOMPARE(session.smoothing().beta, 0.007);
        session.setSmoothing({2.0, 0.5, 1.0});
        QCOMPARE(session.smoothing().minCutoffHz, 2.0);
        QCOMPARE(session.smoothing().beta, 0.5);
    }
};

QTEST_MAIN(TestGazePlugins)
#include "tst_gazeplugins.moc"
