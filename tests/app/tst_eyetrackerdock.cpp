// The eye-tracker dock with the real gaze plugins of the build tree: SOURCE
// strings from the controls, a replay driving gaze points, a fake Open Gaze
// tracker (connect, points, a drop and the reconnect, malformed records),
// recording a CSV that replays, and the filter and governor settings.
#include "EyeTrackerDock.h"
#include "ReplayCsv.h"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFile>
#include <QLabel>
#include <QLineEdit>
#include <QPointer>
#include <QPushButton>
#include <QSignalSpy>
#include <QSpinBox>
#include <QTcpServer>
#include <QTcpSocket>
#include <QTemporaryDir>
#include <QTest>

using namespace fovea;

namespace {

constexpr int Patience = 20000; // ms; generous for a loaded machine

const QByteArray EnableCommands = "<SET ID=\"ENABLE_SEND_POG_FIX\" STATE=\"1\" />\r\n"
                                  "<SET ID=\"ENABLE_SEND_DATA\" STATE=\"1\" />\r\n";

QByteArray rec(double x, double y, int valid) {
    return QStringLiteral("<REC TIME=\"1.5\" FPOGX=\"%1\" FPOGY=\"%2\" FPOGS=\"0.1\" FPOGD=\"0.2\" "
                          "FPOGID=\"7\" FPOGV=\"%3\" />\r\n")
        .arg(x)
        .arg(y)
        .arg(valid)
        .toUtf8();
}

// An Open Gaze tracker on 127.0.0.1 that records what clients send and
// sends what the test asks (the protocol as in tests/tools/tst_opengaze.cpp).
class FakeTracker : public QObject {
  public:
    FakeTracker() {
        connect(&m_server, &QTcpServer::newConnection, this, [this] {
            while (QTcpSocket* s = m_server.nextPendingConnection()) {
                m_client = s;
                m_received.append(QByteArray());
                const qsizetype index = m_received.size() - 1;
                connect(s, &QTcpSocket::readyRead, this, [this, s, index] { m_received[index] += s->readAll(); });
            }
        });
    }
    bool listen(quint16 port = 0) { return m_server.listen(QHostAddress::LocalHost, port); }
    quint16 port() const { return m_server.serverPort(); }
    void stopListening() { m_server.close(); }
    bool send(const QByteArray& bytes) {
        if (!m_client)
            return false;
        m_client->write(bytes);
        return m_client->flush();
    }
    void drop() {
        if (m_client)
            m_client->disconnectFromHost();
    }
    qsizetype connections() const { return m_received.size(); }
    QByteArray received(qsizetype index) const { return index < m_received.size() ? m_received[index] : QByteArray(); }

  private:
    QTcpServer m_server;
    QPointer<QTcpSocket> m_client;
    QList<QByteArray> m_received;
};

template <typename W> W* child(QWidget& dock, const char* name) {
    W* w = dock.findChild<W*>(name);
    if (!w)
        qFatal("no %s in the dock", name);
    return w;
}

QString stateText(EyeTrackerDock& dock) { return child<QLabel>(dock, "gazeStateLabel")->text(); }
QString errorText(EyeTrackerDock& dock) { return child<QLabel>(dock, "gazeErrorLabel")->text(); }

struct Point {
    double x, y;
    bool valid;
};

// Every gazePoint the dock emitted.
struct Points {
    QList<Point> all;
    explicit Points(EyeTrackerDock& dock) {
        QObject::connect(&dock, &EyeTrackerDock::gazePoint, &dock,
                         [this](double x, double y, bool valid) { all << Point{x, y, valid}; });
    }
};

void chooseScheme(EyeTrackerDock& dock, const QString& scheme) {
    auto* combo = child<QComboBox>(dock, "gazeSourceCombo");
    combo->setCurrentIndex(combo->findData(scheme));
}

} // namespace

class TestEyeTrackerDock : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;

    QString write(const QString& name, const QByteArray& text) {
        QFile f(m_dir.filePath(name));
        if (!f.open(QIODevice::WriteOnly))
            qFatal("cannot write %s", qPrintable(f.fileName()));
        f.write(text);
        return f.fileName();
    }

    // A dock connected to a fake tracker through its controls.
    void connectToTracker(EyeTrackerDock& dock, FakeTracker& tracker) {
        QVERIFY(tracker.listen());
        chooseScheme(dock, "opengaze");
        child<QSpinBox>(dock, "gazePortSpinBox")->setValue(tracker.port());
        child<QPushButton>(dock, "gazeConnectButton")->click();
        QTRY_VERIFY_WITH_TIMEOUT(stateText(dock).startsWith("Connected"), Patience);
        QTRY_COMPARE_WITH_TIMEOUT(tracker.received(0), EnableCommands, Patience);
        QCOMPARE(child<QPushButton>(dock, "gazeConnectButton")->text(), QString("Disconnect"));
    }

  private slots:
    void initTestCase() {
        QVERIFY(m_dir.isValid());
        qputenv("FOVEA_PLUGIN_PATH", FOVEA_BUILD_PLUGIN_DIR);
    }

    void everyPartHasItsNameTwice() {
        EyeTrackerDock dock;
        QCOMPARE(dock.objectName(), QString("eyeTrackerDock"));
        QCOMPARE(dock.accessibleName(), QString("eyeTrackerDock"));
        for (const char* name :
             {"gazeSourceCombo", "gazeHostEdit", "gazePortSpinBox", "gazeReplayFileEdit", "gazeReplayBrowseButton",
              "gazeConnectButton", "gazeStateLabel", "gazeErrorLabel", "gazeMinCutoffSpinBox", "gazeBetaSpinBox",
              "gazeDerivativeCutoffSpinBox", "targetFpsSpinBox", "governorEnabledCheckBox", "gazeRecordButton"}) {
            QWidget* w = dock.findChild<QWidget*>(name);
            QVERIFY2(w, name);
            QCOMPARE(w->accessibleName(), QString(name));
        }
    }

    void offersThePluginsFound() {
        EyeTrackerDock dock;
        auto* combo = child<QComboBox>(dock, "gazeSourceCombo");
        QStringList schemes;
        for (int i = 0; i < combo->count(); ++i)
            schemes << combo->itemData(i).toString();
        QCOMPARE(schemes, (QStringList{"mouse", "opengaze", "replay"}));
        QCOMPARE(dock.sourceString(), QString("mouse"));
        QCOMPARE(stateText(dock), QString("Not connected"));
        QVERIFY(errorText(dock).isEmpty());
    }

    void buildsTheSourceStrings() {
        EyeTrackerDock dock;
        chooseScheme(dock, "opengaze");
        QCOMPARE(dock.sourceString(), QString("opengaze://127.0.0.1:4242"));
        child<QLineEdit>(dock, "gazeHostEdit")->setText("::1");
        child<QSpinBox>(dock, "gazePortSpinBox")->setValue(5000);
        QCOMPARE(dock.sourceString(), QString("opengaze://[::1]:5000"));
        chooseScheme(dock, "replay");
        child<QLineEdit>(dock, "gazeReplayFileEdit")->setText("/data/walk.csv");
        QCOMPARE(dock.sourceString(), QString("replay:/data/walk.csv"));

        dock.setSourceString("opengaze://tracker.local:4343");
        QCOMPARE(dock.sourceString(), QString("opengaze://tracker.local:4343"));
        dock.setSourceString("replay:/tmp/a:b.csv");
        QCOMPARE(dock.sourceString(), QString("replay:/tmp/a:b.csv"));
        dock.setSourceString("mouse");
        QCOMPARE(dock.sourceString(), QString("mouse"));
    }

    void aReplayDrivesGazePoints() {
        const QString csv = write("walk.csv", "t,x,y,valid\n0,0.2,0.3,1\n0.01,0.21,0.31,1\n0.02,,,0\n"
                                              "0.03,0.23,0.33,1\n0.04,0.24,0.34,1\n");
        EyeTrackerDock dock;
        Points points(dock);
        QSignalSpy states(&dock, &EyeTrackerDock::connectionStateChanged);
        QVERIFY(dock.connectSource("replay:" + csv));
        QTRY_COMPARE_WITH_TIMEOUT(points.all.size(), 5, Patience);
        QCOMPARE(points.all[0].x, 0.2); // the 1€ filter starts at the first point
        QCOMPARE(points.all[0].y, 0.3);
        QVERIFY(points.all[0].valid);
        QVERIFY(!points.all[2].valid); // a blink holds the last point
        QCOMPARE(points.all[2].x, points.all[1].x);
        for (const Point& p : points.all)
            QVERIFY(p.x > 0.19 && p.x < 0.25 && p.y > 0.29 && p.y < 0.35);
        QTRY_VERIFY_WITH_TIMEOUT(stateText(dock).startsWith("Finished"), Patience);
        QCOMPARE(states.last()[0].value<GazeSource::State>(), GazeSource::State::Finished);
        QCOMPARE(child<QPushButton>(dock, "gazeConnectButton")->text(), QString("Connect"));
        QVERIFY(errorText(dock).isEmpty());
    }

    void theConnectButtonPlaysTheChosenFile() {
        const QString csv = write("short.csv", "t,x,y,valid\n0,0.5,0.5,1\n0.01,0.5,0.5,1\n");
        EyeTrackerDock dock;
        Points points(dock);
        chooseScheme(dock, "replay");
        child<QPushButton>(dock, "gazeConnectButton")->click(); // no file yet
        QVERIFY(errorText(dock).contains("Choose a recording"));
        child<QLineEdit>(dock, "gazeReplayFileEdit")->setText(csv);
        child<QPushButton>(dock, "gazeConnectButton")->click();
        QTRY_COMPARE_WITH_TIMEOUT(points.all.size(), 2, Patience);
        QVERIFY(errorText(dock).isEmpty());
    }

    void malformedReplayRowsShowInTheErrorLabel() {
        const QString csv = write("bad.csv", "t,x,y,valid\n0,0.2,0.3,1\nzero,0.2,0.3,1\n0.02,0.2,0.3,1\n");
        EyeTrackerDock dock;
        Points points(dock);
        QVERIFY(dock.connectSource("replay:" + csv));
        QTRY_COMPARE_WITH_TIMEOUT(points.all.size(), 2, Patience);
        QVERIFY2(errorText(dock).contains("line 3"), qPrintable(errorText(dock)));
        QVERIFY(!child<QLabel>(dock, "gazeErrorLabel")->isHidden());
    }

    void aSourceThatCannotOpenSaysWhy() {
        EyeTrackerDock dock;
        QVERIFY(!dock.connectSource("replay:" + m_dir.filePath("missing.csv")));
        QVERIFY2(errorText(dock).contains("cannot read"), qPrintable(errorText(dock)));
        QCOMPARE(stateText(dock), QString("Not connected"));
        QVERIFY(!dock.connectSource("tobii://somewhere"));
        QVERIFY2(errorText(dock).contains("unknown gaze source"), qPrintable(errorText(dock)));
        QVERIFY(!dock.isActive());
    }

    void openGazeDeliversPointsAndReconnectsAfterADrop() {
        FakeTracker tracker;
        QStringList errors; // every error, not only the one the label shows
        EyeTrackerDock dock;
        Points points(dock);
        connect(&dock.session(), &GazeSession::errorOccurred, &dock, [&errors](const QString& e) { errors << e; });
        connectToTracker(dock, tracker);
        if (QTest::currentTestFailed())
            return;
        QVERIFY(tracker.send(rec(0.2, 0.3, 1)));
        QTRY_COMPARE_WITH_TIMEOUT(points.all.size(), 1, Patience);
        QCOMPARE(points.all[0].x, 0.2);
        QCOMPARE(points.all[0].y, 0.3);
        QVERIFY(points.all[0].valid);

        // Nobody listens while the connection is down, so the state stays visible.
        const quint16 port = tracker.port();
        tracker.stopListening();
        tracker.drop();
        QTRY_VERIFY_WITH_TIMEOUT(stateText(dock).contains("reconnecting"), Patience);
        QTRY_VERIFY_WITH_TIMEOUT(errors.join('\n').contains("closed the connection"), Patience);
        QVERIFY(!errorText(dock).isEmpty());
        QCOMPARE(child<QPushButton>(dock, "gazeConnectButton")->text(), QString("Disconnect"));
        QVERIFY(tracker.listen(port));
        QTRY_COMPARE_WITH_TIMEOUT(tracker.connections(), 2, Patience);
        QTRY_VERIFY_WITH_TIMEOUT(stateText(dock).startsWith("Connected"), Patience);
        QTRY_COMPARE_WITH_TIMEOUT(tracker.received(1), EnableCommands, Patience);
        QVERIFY(tracker.send(rec(0.6, 0.7, 1)));
        QTRY_COMPARE_WITH_TIMEOUT(points.all.size(), 2, Patience);
        QVERIFY(points.all[1].x > 0.2 && points.all[1].x <= 0.6);

        child<QPushButton>(dock, "gazeConnectButton")->click();
        QCOMPARE(stateText(dock), QString("Not connected"));
        QCOMPARE(child<QPushButton>(dock, "gazeConnectButton")->text(), QString("Connect"));
        QVERIFY(!dock.isActive());
    }

    void malformedOpenGazeRecordsShowInTheErrorLabel() {
        FakeTracker tracker;
        EyeTrackerDock dock;
        Points points(dock);
        connectToTracker(dock, tracker);
        if (QTest::currentTestFailed())
            return;
        QVERIFY(tracker.send("not xml at all\r\n" + rec(0.4, 0.4, 1)));
        QTRY_COMPARE_WITH_TIMEOUT(points.all.size(), 1, Patience);
        QTRY_VERIFY_WITH_TIMEOUT(errorText(dock).contains(QString("127.0.0.1:%1").arg(tracker.port())), Patience);
        QVERIFY(stateText(dock).startsWith("Connected")); // it goes on
    }

    void recordingWritesACsvTheReplayReadsBack() {
        const QString input = write("in.csv", "t,x,y,valid\n5,0.1,0.2,1\n5.01,0.15,0.25,1\n5.02,,,0\n"
                                              "5.03,0.3,0.4,1\n");
        const QString recorded = m_dir.filePath("recorded.csv");
        EyeTrackerDock dock;
        dock.setRecordPath(recorded);
        auto* record = child<QPushButton>(dock, "gazeRecordButton");
        record->click();
        QVERIFY(dock.isRecording());
        QCOMPARE(record->text(), QString("Stop recording"));
        QVERIFY(dock.connectSource("replay:" + input));
        QTRY_VERIFY_WITH_TIMEOUT(stateText(dock).startsWith("Finished"), Patience);
        record->click();
        QVERIFY(!dock.isRecording());

        QFile file(recorded);
        QVERIFY(file.open(QIODevice::ReadOnly));
        const ReplayCsv csv = parseReplayCsv(file);
        QVERIFY2(csv.fatal.isEmpty(), qPrintable(csv.fatal));
        QVERIFY2(csv.errors.isEmpty(), qPrintable(csv.errors.join("; ")));
        QCOMPARE(csv.samples.size(), 4);
        QCOMPARE(csv.samples[0].t, 0.0); // the recording starts at 0
        QCOMPARE(csv.samples[1].x, 0.15); // raw, not smoothed
        QVERIFY(!csv.samples[2].valid);
        QCOMPARE(csv.samples[3].y, 0.4);

        Points points(dock);
        QVERIFY(dock.connectSource("replay:" + recorded));
        QTRY_COMPARE_WITH_TIMEOUT(points.all.size(), 4, Patience);
    }

    void aRecordingThatCannotBeWrittenSaysWhy() {
        EyeTrackerDock dock;
        dock.setRecordPath(m_dir.filePath("no/such/folder/gaze.csv"));
        child<QPushButton>(dock, "gazeRecordButton")->click();
        QVERIFY(!dock.isRecording());
        QVERIFY2(errorText(dock).contains("cannot write"), qPrintable(errorText(dock)));
    }

    void filterParametersReachTheSession() {
        EyeTrackerDock dock;
        QCOMPARE(child<QDoubleSpinBox>(dock, "gazeMinCutoffSpinBox")->value(), 1.0);
        QCOMPARE(child<QDoubleSpinBox>(dock, "gazeBetaSpinBox")->value(), 0.007);
        QCOMPARE(child<QDoubleSpinBox>(dock, "gazeDerivativeCutoffSpinBox")->value(), 1.0);
        QSignalSpy changed(&dock, &EyeTrackerDock::smoothingChanged);
        child<QDoubleSpinBox>(dock, "gazeMinCutoffSpinBox")->setValue(2.5);
        child<QDoubleSpinBox>(dock, "gazeBetaSpinBox")->setValue(0.02);
        child<QDoubleSpinBox>(dock, "gazeDerivativeCutoffSpinBox")->setValue(3);
        QCOMPARE(changed.size(), 3);
        QCOMPARE(dock.session().smoothing().minCutoffHz, 2.5);
        QCOMPARE(dock.session().smoothing().beta, 0.02);
        QCOMPARE(dock.session().smoothing().derivativeCutoffHz, 3.0);
        dock.setSmoothing({0.5, 0.1, 2});
        QCOMPARE(changed.size(), 3);
        QCOMPARE(dock.session().smoothing().minCutoffHz, 0.5);
        QCOMPARE(child<QDoubleSpinBox>(dock, "gazeBetaSpinBox")->value(), 0.1);
        // A new connection keeps them.
        const QString csv = write("keep.csv", "t,x,y,valid\n0,0.5,0.5,1\n");
        QVERIFY(dock.connectSource("replay:" + csv));
        QCOMPARE(dock.session().smoothing().derivativeCutoffHz, 2.0);
    }

    void governorSettings() {
        EyeTrackerDock dock;
        QVERIFY(!dock.governorEnabled());
        QCOMPARE(dock.targetFps(), 30.0);
        QSignalSpy spy(&dock, &EyeTrackerDock::governorChanged);
        child<QCheckBox>(dock, "governorEnabledCheckBox")->click();
        QCOMPARE(spy.size(), 1);
        QCOMPARE(spy[0][0].toBool(), true);
        QCOMPARE(spy[0][1].toDouble(), 30.0);
        child<QDoubleSpinBox>(dock, "targetFpsSpinBox")->setValue(45);
        QCOMPARE(spy.size(), 2);
        QCOMPARE(spy[1][1].toDouble(), 45.0);
        dock.setGovernor(false, 60);
        QCOMPARE(spy.size(), 2);
        QVERIFY(!dock.governorEnabled());
        QCOMPARE(dock.targetFps(), 60.0);
    }
};

QTEST_MAIN(TestEyeTrackerDock)
#include "tst_eyetrackerdock.moc"
