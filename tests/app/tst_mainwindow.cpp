// The real MainWindow under Xvfb: opens the phantom, shows the CPU render of
// the scene in CPU-only mode, and follows the window/level dock. The hybrid
// frame has its own suite (tst_hybridworkstation).
#include "CpuSceneRenderer.h"
#include "GuardedApplication.h"
#include "MainWindow.h"
#include "VolumeLoader.h"
#include "VolumeView.h"
#include "WorkstationCheck.h"
#include "ViewArea.h"
#include "SliceView.h"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QJsonArray>
#include <QMenu>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QSignalSpy>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>

#include <stdexcept>

using namespace fovea;

class TestMainWindow : public QObject {
    Q_OBJECT

    static QImage expectedFrame(const Scene& scene) {
        CpuSceneRenderer renderer(loadVolume(scene.volume).volume);
        return renderer.render(scene).image;
    }

    // Shows the window at 900 x 600 with phantom:tiny's first frame.
    static bool showTinyPhantom(MainWindow& window) {
        window.resize(900, 600);
        window.show();
        if (!QTest::qWaitForWindowExposed(&window))
            return false;
        QSignalSpy shown(&window, &MainWindow::frameShown);
        window.openVolume("phantom:tiny");
        return shown.wait(60000);
    }

  private slots:
    void initTestCase() {
        QCoreApplication::setOrganizationName("FoveaTests");
        QSettings().setValue("render/progressiveRefinement", false); // frames are compared with the context
        auto* app = qobject_cast<GuardedApplication*>(qApp);
        QVERIFY(app);
        // As main.cpp wires it for the one workstation window: here, whichever is open.
        connect(app, &GuardedApplication::uncaughtError, this, [](const QString& message) {
            for (QWidget* w : QApplication::topLevelWidgets())
                if (auto* window = qobject_cast<MainWindow*>(w))
                    window->showError(message);
        });
    }

    void opensThePhantomAndShowsTheCpuRender() {
        MainWindow window;
        QVERIFY(showTinyPhantom(window));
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
        QVERIFY(presets->currentText().startsWith("Angio"));
        // Over a colour map a W/L preset windows the slices only: the 3-D TF keeps its bytes.
        auto* vr = window.findChild<QComboBox*>("vrPresetCombo");
        QVERIFY(vr);
        const int bone = vr->findText("CT Bone", Qt::MatchStartsWith);
        QVERIFY(bone > 0);
        vr->setCurrentIndex(bone);
        emit vr->activated(bone); // as a user's choice
        QVERIFY(!window.scene().tf.windowLevel());
        const TransferFunction colours = window.scene().tf;
        const int lung = presets->findText("Lung", Qt::MatchStartsWith);
        QVERIFY(lung > 0);
        presets->setCurrentIndex(lung);
        emit presets->activated(lung);
        QCOMPARE(window.scene().tf, colours);
        QCOMPARE(window.viewArea()->sliceView(SliceOrientation::Axial)->window().level, -500.0);
        // Edit > Undo takes the preset back to the ramp before it, Redo brings it again.
        auto* undo = window.findChild<QAction*>("undoAction");
        auto* redo = window.findChild<QAction*>("redoAction");
        QVERIFY(undo && redo && undo->isEnabled());
        QCOMPARE(undo->shortcut(), QKeySequence(Qt::CTRL | Qt::Key_Z));
        undo->trigger();
        QVERIFY(window.scene().tf.windowLevel());
        QCOMPARE(window.scene().tf.windowLevel()->level, 50.0);
        QCOMPARE(window.findChild<QDoubleSpinBox*>("levelSpinBox")->value(), 50.0);
        redo->trigger();
        QCOMPARE(window.scene().tf, colours);
        QVERIFY(test::waitIdle(window));
        QCOMPARE(window.view()->lastFrame(), expectedFrame(window.scene()));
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

    // Hostile input while a volume is shown: a broken file, a hostile
    // scene, an exception out of an event handler. Each is a plain-words
    // message; the volume, the scene and the picture stay; the program goes on.
    void hostileInputKeepsTheVolumeAndScene() {
        MainWindow window;
        window.resize(700, 500);
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        QSignalSpy loaded(&window, &MainWindow::volumeLoaded);
        window.openVolume("phantom:tiny");
        QVERIFY(loaded.wait(60000));
        const QJsonObject before = window.sceneJson();

        QTemporaryDir dir;
        QFile bomb(dir.filePath("bomb.mha"));
        QVERIFY(bomb.open(QIODevice::WriteOnly));
        bomb.write("ObjectType = Image\nNDims = 3\nDimSize = 1024 1024 512\nElementType = MET_DOUBLE\n"
                   "ElementDataFile = LOCAL\n");
        bomb.close();
        QSignalSpy failed(&window, &MainWindow::loadFailed);
        window.openVolume(bomb.fileName());
        QVERIFY(failed.wait(20000));
        QCOMPARE(window.sceneJson(), before);
        QVERIFY(window.controller()->hasVolume());
        QVERIFY2(window.lastError().contains("bomb.mha"), qPrintable(window.lastError()));

        QFile scene(dir.filePath("hostile.json"));
        QVERIFY(scene.open(QIODevice::WriteOnly));
        scene.write(R"({"volume": "phantom:tiny", "sample_distance": 1e-7})");
        scene.close();
        QVERIFY(!window.loadScene(scene.fileName()));
        QCOMPARE(window.sceneJson(), before);

        // An exception escaping a slot reaches the application's barrier.
        auto* app = qobject_cast<GuardedApplication*>(qApp);
        QVERIFY(app);
        QSignalSpy caught(app, &GuardedApplication::uncaughtError);
        QTimer::singleShot(0, &window, [] { throw std::runtime_error("a test's deliberate failure"); });
        QTRY_COMPARE_WITH_TIMEOUT(caught.size(), 1, 10000);
        QVERIFY(window.lastError().contains("deliberate failure"));
        QCOMPARE(window.sceneJson(), before);
        QVERIFY(window.isVisible());
    }

    // First open, with nothing saved: the window takes about 80 % of the
    // screen, the docks one tabbed column, the 3-D view most of it; Reset
    // Layout brings that back after the docks were moved and closed.
    void opensWithTheViewTakingMostOfTheWindow() {
        QSettings().remove("mainWindow");
        MainWindow window;
        window.placeOnScreen();
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        const QRect screen = window.screen()->availableGeometry();
        QVERIFY2(window.width() >= screen.width() * 0.75 && window.height() >= screen.height() * 0.75,
                 qPrintable(QString("%1 x %2").arg(window.width()).arg(window.height())));
        auto viewShare = [&] {
            return double(window.view()->width() * window.view()->height()) / double(window.width() * window.height());
        };
        QTRY_VERIFY2_WITH_TIMEOUT(viewShare() >= 0.55, qPrintable(QString::number(viewShare())), 5000);
        qInfo("window %d x %d, view %d x %d: %.0f %% of the window", window.width(), window.height(),
              window.view()->width(), window.view()->height(), 100 * viewShare());

        auto* lens = window.findChild<QDockWidget*>("lensDock");
        auto* windowLevel = window.findChild<QDockWidget*>("windowLevelDock");
        QVERIFY(lens && windowLevel);
        lens->close();
        window.removeDockWidget(windowLevel);
        window.addDockWidget(Qt::LeftDockWidgetArea, windowLevel);
        windowLevel->show();
        auto* reset = window.findChild<QAction*>("resetLayoutAction");
        QVERIFY(reset);
        reset->trigger();
        QTRY_VERIFY_WITH_TIMEOUT(lens->isVisible(), 5000);
        QCOMPARE(window.dockWidgetArea(windowLevel), Qt::RightDockWidgetArea);
        QTRY_VERIFY_WITH_TIMEOUT(viewShare() >= 0.55, 5000);
    }

    // The toolbar's standard views set LPS cameras and the letters at the
    // view's edges follow; a volume opens on the anterior view, head up.
    void standardViewsAndEdgeLetters() {
        MainWindow window;
        QVERIFY(showTinyPhantom(window));
        auto direction = [&] { return window.scene().camera->directionOfProjection(); };
        QVERIFY(norm(direction() - Vec3{0, 1, 0}) < 1e-9);
        QVERIFY(norm(normalized(window.scene().camera->viewUp) - Vec3{0, 0, 1}) < 1e-9);
        QTRY_COMPARE_WITH_TIMEOUT(window.view()->edgeLetters(), (EdgeLetters{"R", "L", "S", "I"}), 10000);
        const struct {
            const char* action;
            Vec3 direction, up;
            EdgeLetters letters;
        } views[] = {
            {"posteriorViewAction", {0, -1, 0}, {0, 0, 1}, {"L", "R", "S", "I"}},
            {"leftViewAction", {-1, 0, 0}, {0, 0, 1}, {"A", "P", "S", "I"}},
            {"rightViewAction", {1, 0, 0}, {0, 0, 1}, {"P", "A", "S", "I"}},
            {"superiorViewAction", {0, 0, -1}, {0, -1, 0}, {"L", "R", "A", "P"}},
            {"inferiorViewAction", {0, 0, 1}, {0, -1, 0}, {"R", "L", "A", "P"}},
            {"anteriorViewAction", {0, 1, 0}, {0, 0, 1}, {"R", "L", "S", "I"}},
        };
        for (const auto& v : views) {
            auto* action = window.findChild<QAction*>(v.action);
            QVERIFY2(action, v.action);
            action->trigger();
            QVERIFY2(norm(direction() - v.direction) < 1e-9, v.action);
            QVERIFY2(norm(normalized(window.scene().camera->viewUp) - v.up) < 1e-9, v.action);
            QTRY_COMPARE_WITH_TIMEOUT(window.view()->edgeLetters(), v.letters, 10000);
        }
    }

    void helpNamesTheBindingsAndTheLibraries() {
        MainWindow window;
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        window.findChild<QAction*>("aboutAction")->trigger();
        auto* about = window.findChild<QMessageBox*>("aboutDialog");
        QVERIFY(about);
        for (const char* part : {"Fovea", "Qt", "DCMTK", "ITK", "VTK", "OpenGL renderer"})
            QVERIFY2(about->text().contains(part), part);
        about->close();
        window.findChild<QAction*>("bindingsAction")->trigger();
        auto* bindings = window.findChild<QMessageBox*>("bindingsDialog");
        QVERIFY(bindings);
        QVERIFY(bindings->text().contains("Rotate") && bindings->text().contains("Ctrl+1"));
        bindings->close();
    }

    // A volume beyond the memory budget is cached: opened again it is mapped
    // from the cache, and File > Remove Cached Volumes frees that disk
    // while the open volume keeps rendering.
    void cachedVolumesCanBeRemovedFromTheFileMenu() {
        QTemporaryDir home;
        qputenv("XDG_CACHE_HOME", home.path().toLocal8Bit());
        struct Restore { // the later tests get the default cache and policy
            ~Restore() {
                qunsetenv("XDG_CACHE_HOME");
                setVoxelStoragePolicy({});
            }
        } restore;
        MainWindow window;
        window.resize(900, 600);
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        QSignalSpy shown(&window, &MainWindow::frameShown);
        window.setSceneJson({{"volume", "phantom:tiny"}, {"mode", "cpu"}, {"memory_budget_mib", 0.25}});
        QVERIFY(shown.wait(60000));
        auto* remove = window.findChild<QAction*>("removeCachedVolumesAction");
        QVERIFY(remove);
        auto* file = window.findChild<QMenu*>("fileMenu");
        emit file->aboutToShow();
        QVERIFY2(remove->isEnabled() && remove->text().contains("(1, "), qPrintable(remove->text()));
        shown.clear();
        window.openVolume("phantom:tiny");
        QVERIFY(shown.wait(60000));
        QVERIFY2(window.statusBar()->currentMessage().contains("volume cache"),
                 qPrintable(window.statusBar()->currentMessage()));
        remove->trigger();
        QVERIFY2(window.statusBar()->currentMessage().startsWith("Removed 1 cached volume"),
                 qPrintable(window.statusBar()->currentMessage()));
        QVERIFY(!remove->isEnabled());
        QCOMPARE(QDir(home.filePath("FoveaTests/tst_mainwindow/volumes")).entryList(QDir::Files).size(), 0);
        const QImage before = window.view()->lastFrame();
        window.findChild<QDoubleSpinBox*>("levelSpinBox")->setValue(400);
        QTRY_VERIFY_WITH_TIMEOUT(window.view()->lastFrame() != before, 60000);
    }

    // The Rendering dock's memory budget is the machine's setting, and the
    // next volume opened goes by it.
    void theMemoryBudgetFieldIsTheSetting() {
        struct Restore {
            ~Restore() {
                QSettings().remove("memory/budgetMiB");
                setVoxelStoragePolicy({});
            }
        } restore;
        QSettings().remove("memory/budgetMiB");
        MainWindow window;
        auto* budget = window.findChild<QDoubleSpinBox*>("memoryBudgetSpinBox");
        auto* automatic = window.findChild<QCheckBox*>("memoryBudgetAutoCheckBox");
        QVERIFY(budget && automatic);
        QCOMPARE(budget->accessibleName(), QString("memoryBudgetSpinBox"));
        QVERIFY(automatic->isChecked() && !budget->isEnabled());
        automatic->setChecked(false);
        QVERIFY(budget->isEnabled());
        budget->setValue(3072);
        QCOMPARE(QSettings().value("memory/budgetMiB").toDouble(), 3072.0);
        QVERIFY(showTinyPhantom(window));
        QCOMPARE(voxelStoragePolicy().memoryBudgetBytes, int64_t(3072) << 20);
        automatic->setChecked(true);
        QVERIFY(!QSettings().contains("memory/budgetMiB"));
        QVERIFY(!budget->isEnabled());
    }

    // The Rendering dock's gradient-opacity points reach the scene file.
    void gradientOpacityPointsReachTheScene() {
        MainWindow window;
        QVERIFY(showTinyPhantom(window));
        auto* add = window.findChild<QPushButton*>("gradientOpacityAddButton");
        QVERIFY(add);
        add->click();
        add->click();
        const QJsonArray points = window.sceneJson()["shading"].toObject()["gradient_opacity"].toArray();
        QCOMPARE(points.size(), 2);
        QCOMPARE(points[1].toArray()[0].toDouble(), 100.0);
        QCOMPARE(window.scene().shading.gradientOpacity.size(), size_t(2));
    }
};

int main(int argc, char** argv) {
    setDefaultSurfaceFormat();
    GuardedApplication app(argc, argv); // the workstation's own, with its exception barrier
    TestMainWindow test;
    return QTest::qExec(&test, argc, argv);
}
#include "tst_mainwindow.moc"
