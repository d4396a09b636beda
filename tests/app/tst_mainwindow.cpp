// The real MainWindow under Xvfb: opens the phantom, shows the CPU render of
// the scene in CPU-only mode, and follows the window/level dock. The hybrid
// frame has its own suite (tst_hybridworkstation).
#include "CpuSceneRenderer.h"
#include "MainWindow.h"
#include "VolumeLoader.h"
#include "VolumeView.h"

#include <QApplication>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QSignalSpy>
#include <QTest>

using namespace fovea;

class TestMainWindow : public QObject {
    Q_OBJECT

    static QImage expectedFrame(const Scene& scene) {
        CpuSceneRenderer renderer(loadVolume(scene.volume).volume);
        return renderer.render(scene).image;
    }

  private slots:
    void initTestCase() { QCoreApplication::setOrganizationName("FoveaTests"); }

    void opensThePhantomAndShowsTheCpuRender() {
        MainWindow window;
        window.resize(900, 600);
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        QSignalSpy shown(&window, &MainWindow::frameShown);
        window.openVolume("phantom:tiny");
        QVERIFY(shown.wait(60000));
        auto* mode = window.findChild<QComboBox*>("renderModeCombo");
        QVERIFY(mode);
        mode->setCurrentIndex(mode->findData(int(RenderMode::Cpu)));
        QTRY_COMPARE_WITH_TIMEOUT(window.scene().mode, RenderMode::Cpu, 10000);

        for (const char* name : {"mainWindow", "volumeView", "windowLevelDock", "levelSpinBox",
                                 "widthSpinBox", "windowPresetCombo", "renderingDock", "renderModeCombo",
                                 "sampleDistanceSpinBox", "vramBudgetSpinBox", "contextScaleLabel",
                                 "performanceDock", "fpsLabel", "contextMsLabel", "roiMsLabel",
                                 "roiPercentLabel", "frameTimePlot"}) {
            QWidget* w = name == QByteArray("mainWindow") ? &window : window.findChild<QWidget*>(name);
            QVERIFY2(w, name);
            QCOMPARE(w->accessibleName(), QString(name));
        }
        QTRY_COMPARE_WITH_TIMEOUT(window.view()->lastFrame(), expectedFrame(window.scene()), 60000);
        const QImage frame = window.view()->lastFrame();
        QCOMPARE(frame.size(), window.view()->pixelSize());

        // Window/level: the frame follows the dock.
        auto* level = window.findChild<QDoubleSpinBox*>("levelSpinBox");
        level->setValue(400);
        QTRY_VERIFY_WITH_TIMEOUT(window.view()->lastFrame() != frame, 60000);
        QTRY_COMPARE_WITH_TIMEOUT(window.view()->lastFrame(), expectedFrame(window.scene()), 60000);
        QCOMPARE(window.scene().tf.windowLevel()->level, 400.0);
        // The preset box names a preset only while the window matches it.
        auto* presets = window.findChild<QComboBox*>("windowPresetCombo");
        QCOMPARE(presets->currentIndex(), 0);
        level->setValue(50);
        QVERIFY(presets->currentText().startsWith("Paper"));
    }

    void sceneJsonRoundTripsThroughTheWindow() {
        MainWindow window;
        window.show();
        QSignalSpy shown(&window, &MainWindow::frameShown);
        window.openVolume("phantom:tiny");
        QVERIFY(shown.wait(60000));
        QJsonObject json = window.sceneJson();
        QCOMPARE(json["volume"].toString(), QString("phantom:tiny"));
        json["mode"] = "cpu";
        json["tf"] = QJsonObject{{"window", QJsonObject{{"level", -500}, {"width", 1400}}}};
        window.setSceneJson(json);
        QCOMPARE(window.findChild<QDoubleSpinBox*>("levelSpinBox")->value(), -500.0);
        QTRY_COMPARE_WITH_TIMEOUT(window.view()->lastFrame(), expectedFrame(window.scene()), 60000);
    }

    void badVolumeIsReportedNotCrashed() {
        MainWindow window;
        window.show();
        QSignalSpy failed(&window, &MainWindow::loadFailed);
        window.openVolume("/no/such/file.mha");
        QVERIFY(failed.wait(20000));
        QVERIFY(failed.first().first().toString().contains("/no/such/file.mha"));
    }
};

int main(int argc, char** argv) {
    setDefaultSurfaceFormat();
    QApplication app(argc, argv);
    TestMainWindow test;
    return QTest::qExec(&test, argc, argv);
}
#include "tst_mainwindow.moc"
