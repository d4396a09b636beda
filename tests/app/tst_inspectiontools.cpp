// Issue 7's tools in the real MainWindow under Xvfb: the virtual lens (ROI
// pixels from the secondary TF, the rest the context with the primary TF),
// localized oversampling, and the gaze-directed ROI driven by the replay
// plugin (deterministic, frame for frame) and by a fake Open Gaze tracker
// (follows the points, survives a dropped connection and malformed records,
// reports errors in the dock).
#include "CpuSceneRenderer.h"
#include "EyeTrackerDock.h"
#include "GazeRoiDriver.h"
#include "LensDock.h"
#include "MainWindow.h"
#include "VolumeLoader.h"
#include "VolumeView.h"
#include "WorkstationCheck.h"

#include <QApplication>
#include <QComboBox>
#include <QLabel>
#include <QPointer>
#include <QScreen>
#include <QSignalSpy>
#include <QTcpServer>
#include <QTcpSocket>
#include <QTemporaryDir>
#include <QTest>

#include <cmath>

using namespace fovea;

namespace {

constexpr int Timeout = test::WorkstationTimeout;
using test::cpuFrame;
using test::sameRegion;

QPointF centreOf(PixelRect r) { return {r.x + r.width / 2.0, r.y + r.height / 2.0}; }

// An Open Gaze tracker on 127.0.0.1 (the protocol of tests/tools/tst_opengaze.cpp).
class FakeTracker : public QObject {
  public:
    FakeTracker() {
        connect(&m_server, &QTcpServer::newConnection, this, [this] {
            while (QTcpSocket* s = m_server.nextPendingConnection())
                m_client = s;
        });
    }
    bool listen(quint16 port = 0) { return m_server.listen(QHostAddress::LocalHost, port); }
    quint16 port() const { return m_server.serverPort(); }
    bool connected() const { return m_client && m_client->state() == QAbstractSocket::ConnectedState; }
    void send(const QByteArray& bytes) {
        if (m_client) {
            m_client->write(bytes);
            m_client->flush();
        }
    }
    void drop() {
        if (m_client)
            m_client->abort();
    }

  private:
    QTcpServer m_server;
    QPointer<QTcpSocket> m_client;
};

QByteArray rec(QPointF f) {
    return QStringLiteral("<REC TIME=\"1\" FPOGX=\"%1\" FPOGY=\"%2\" FPOGS=\"0\" FPOGD=\"0.2\" FPOGID=\"1\" FPOGV=\"1\" />\r\n")
        .arg(f.x())
        .arg(f.y())
        .toUtf8();
}

} // namespace

class TestInspectionTools : public QObject {
    Q_OBJECT
    std::unique_ptr<MainWindow> m_window;
    QTemporaryDir m_dir;

    MainWindow& window() { return *m_window; }
    VolumeView* view() { return m_window->view(); }
    EyeTrackerDock* tracker() { return m_window->findChild<EyeTrackerDock*>("eyeTrackerDock"); }
    bool waitIdle() { return test::waitIdle(*m_window); }
    // The screen fraction the gaze must have to land on view pixel `p`.
    QPointF screenFraction(QPointF p) {
        const QRect screen = view()->screen()->geometry();
        const QPointF global = view()->mapToGlobal(p / view()->devicePixelRatioF());
        return {(global.x() - screen.x()) / screen.width(), (global.y() - screen.y()) / screen.height()};
    }

  private slots:
    void initTestCase() {
        QCoreApplication::setOrganizationName("FoveaTests");
        qputenv("FOVEA_PLUGIN_PATH", FOVEA_BUILD_PLUGIN_DIR);
    }

    void init() {
        m_window = test::openTinyPhantom({1100, 700});
        QVERIFY(m_window);
        QVERIFY(waitIdle());
    }

    void cleanup() { m_window.reset(); }

    void theLensShowsTheSecondaryTfInsideTheRoiOnly() {
        auto* presets = window().findChild<QComboBox*>("lensPresetCombo");
        QVERIFY(presets);
        const int skin = presets->findText("Skin outside", Qt::MatchStartsWith);
        QVERIFY(skin >= 0);
        presets->setCurrentIndex(skin == 1 ? 2 : 1); // another preset first: the dock may show this one already
        presets->setCurrentIndex(skin);
        QTRY_VERIFY_WITH_TIMEOUT(window().scene().lensTf.has_value(), 10000);
        QVERIFY(waitIdle());
        const Scene scene = window().scene();
        const PixelRect roi = *scene.roi;
        const QImage frame = view()->lastFrame();
        QVERIFY(sameRegion(frame, cpuFrame(scene, *scene.lensTf), roi));
        QVERIFY(!sameRegion(frame, cpuFrame(scene, scene.tf), roi)); // the lens really changes them
        const QImage context = window().controller()->contextImage();
        QVERIFY(sameRegion(frame, context, {0, 0, frame.width(), roi.y}));
        QVERIFY(sameRegion(frame, context, {0, roi.y + roi.height, frame.width(), frame.height() - roi.y - roi.height}));
    }

    void oversamplingAppliesInTheRoiOnly() {
        auto* rays = window().findChild<QComboBox*>("raysPerPixelCombo");
        QVERIFY(rays);
        rays->setCurrentIndex(rays->findText("16", Qt::MatchStartsWith));
        QTRY_COMPARE_WITH_TIMEOUT(window().scene().raysPerPixel, 16, 10000);
        QVERIFY(waitIdle());
        const Scene scene = window().scene();
        const QImage frame = view()->lastFrame();
        QVERIFY(sameRegion(frame, cpuFrame(scene, scene.tf, 16), *scene.roi));
        QVERIFY(sameRegion(frame, window().controller()->contextImage(), {0, 0, frame.width(), scene.roi->y}));
        auto* cost = window().findChild<QLabel*>("oversamplingCostLabel");
        QVERIFY(cost && cost->text().contains("ms"));
    }

    void replayDrivesTheRoiTheSameWayEveryTime() {
        // A path across the view in screen fractions, then a rest at its end.
        const QSize size = view()->pixelSize();
        QByteArray csv = "t,x,y,valid\n";
        const QPointF from(size.width() * 0.25, size.height() * 0.3), to(size.width() * 0.7, size.height() * 0.65);
        for (int i = 0; i <= 60; ++i) {
            const QPointF f = screenFraction(from + (to - from) * std::min(1.0, i / 40.0));
            csv += QStringLiteral("%1,%2,%3,%4\n").arg(i * 0.02).arg(f.x()).arg(f.y()).arg(i == 20 ? 0 : 1).toUtf8();
        }
        QFile file(m_dir.filePath("path.csv"));
        QVERIFY(file.open(QIODevice::WriteOnly));
        file.write(csv);
        file.close();
        auto* driver = window().findChild<GazeRoiDriver*>("gazeRoiDriver");
        QVERIFY(driver);
        auto runOnce = [&]() -> std::vector<PixelRect> {
            std::vector<PixelRect> path;
            auto c = connect(driver, &GazeRoiDriver::roiRequested, this, [&](PixelRect r) { path.push_back(r); });
            const bool ok = tracker()->connectSource("replay:" + file.fileName()) &&
                            QTest::qWaitFor([&] { return !tracker()->isActive(); }, Timeout);
            disconnect(c);
            return ok ? path : std::vector<PixelRect>{};
        };
        const std::vector<PixelRect> first = runOnce();
        QVERIFY(first.size() > 10);
        QVERIFY(waitIdle());
        const std::vector<PixelRect> second = runOnce();
        QCOMPARE(second.size(), first.size());
        for (size_t i = 0; i < first.size(); ++i)
            if (first[i] != second[i])
                qWarning("step %zu: %d,%d %dx%d vs %d,%d %dx%d", i, first[i].x, first[i].y, first[i].width,
                         first[i].height, second[i].x, second[i].y, second[i].width, second[i].height);
        QVERIFY(second == first);
        // The ROI came to rest under the end of the path: within 1 % of the
        // view's diagonal (the 1€ filter's lag after the rest grows with the
        // path's length in pixels, so with the view).
        const QPointF centre = centreOf(*window().scene().roi);
        const double tolerance = 0.01 * std::hypot(size.width(), size.height());
        QVERIFY2(std::hypot(centre.x() - to.x(), centre.y() - to.y()) < tolerance,
                 qPrintable(QStringLiteral("%1,%2 vs %3,%4 (%5 px)")
                                .arg(centre.x()).arg(centre.y()).arg(to.x()).arg(to.y()).arg(tolerance)));
        QCOMPARE(view()->roi(), window().scene().roi);
    }

    void anOpenGazeTrackerMovesTheRoiAndSurvivesTrouble() {
        FakeTracker fake;
        QVERIFY(fake.listen());
        QVERIFY(tracker()->connectSource(QStringLiteral("opengaze://127.0.0.1:%1").arg(fake.port())));
        QTRY_VERIFY_WITH_TIMEOUT(fake.connected(), Timeout);
        const QSize size = view()->pixelSize();
        auto sendFor = [&](QPointF target) {
            for (int i = 0; i < 60; ++i) {
                fake.send(rec(screenFraction(target)));
                QTest::qWait(15);
            }
        };
        auto near = [&](QPointF target) {
            const QPointF c = centreOf(*window().scene().roi);
            return std::hypot(c.x() - target.x(), c.y() - target.y()) < 8;
        };
        const QPointF a(size.width() * 0.3, size.height() * 0.4);
        sendFor(a);
        QTRY_VERIFY_WITH_TIMEOUT(near(a), Timeout);

        fake.send("<REC FPOGX=\"not a number\" \r\n<<garbage>>\r\n");
        auto* error = window().findChild<QLabel*>("gazeErrorLabel");
        QVERIFY(error);
        QTRY_VERIFY_WITH_TIMEOUT(!error->text().isEmpty(), Timeout);

        fake.drop(); // the tracker goes away and comes back: the client reconnects
        QTRY_VERIFY_WITH_TIMEOUT(fake.connected(), Timeout);
        const QPointF b(size.width() * 0.65, size.height() * 0.6);
        sendFor(b);
        QTRY_VERIFY_WITH_TIMEOUT(near(b), Timeout);
        tracker()->disconnectSource();
    }
};

int main(int argc, char** argv) {
    setDefaultSurfaceFormat();
    QApplication app(argc, argv);
    TestInspectionTools test;
    return QTest::qExec(&test, argc, argv);
}
#include "tst_inspectiontools.moc"
