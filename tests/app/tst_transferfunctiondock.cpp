// The primary transfer-function editor in the real MainWindow under Xvfb:
// presets change both passes and offer the lens a start, a point dragged on
// the histogram changes the frame and the scene file, and the histogram
// arrives from the background.
#include "DicomWriter.h"
#include "LensDock.h"
#include "MainWindow.h"
#include "TransferFunctionDock.h"
#include "TransferFunctionEditor.h"
#include "VolumeView.h"
#include "WorkstationCheck.h"

#include <QApplication>
#include <QComboBox>
#include <QDockWidget>
#include <QDir>
#include <QJsonArray>
#include <QInputDialog>
#include <QMenu>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTimer>
#include <QToolButton>
#include <QTemporaryDir>
#include <QTest>

using namespace fovea;

class TestTransferFunctionDock : public QObject {
    Q_OBJECT
    std::unique_ptr<MainWindow> m_window;

    MainWindow& window() { return *m_window; }
    bool waitIdle() { return test::waitIdle(*m_window); }
    TransferFunctionEditor* editor() { return window().findChild<TransferFunctionEditor*>("tfEditor"); }

  private slots:
    void initTestCase() {
        QCoreApplication::setOrganizationName("FoveaTests");
        QStandardPaths::setTestModeEnabled(true); // the user presets' data folder is the test's
        QFile::remove(UserPresets::defaultFile());
    }

    void init() {
        m_window = test::openTinyPhantom({1000, 640});
        QVERIFY(m_window);
        QVERIFY(waitIdle());
        auto* dock = window().findChild<QDockWidget*>("transferFunctionDock");
        QVERIFY(dock);
        dock->show();
        dock->raise();
    }

    void cleanup() { m_window.reset(); }

    // Answers the next modal text dialog with `text`, as a user would type it.
    static void answerNextDialog(const QString& text) {
        QTimer::singleShot(0, [text] {
            auto* dialog = qobject_cast<QInputDialog*>(QApplication::activeModalWidget());
            QVERIFY(dialog);
            dialog->setTextValue(text);
            dialog->accept();
        });
    }

    QAction* presetAction(const char* name) {
        auto* button = window().findChild<QToolButton*>("vrPresetMenuButton");
        return button && button->menu() ? button->menu()->findChild<QAction*>(name) : nullptr;
    }

    // Saved from the menu's dialog with the scene's TF, blend and shading; in
    // the box after a restart; choosing it brings them back; renamed,
    // deleted, exported and imported in the same list form.
    void aSavedUserPresetSurvivesARestart() {
        auto* box = window().findChild<QComboBox*>("vrPresetCombo");
        const int bone = box->findText("CT Bone (CT)");
        emit box->activated(bone);
        QVERIFY(waitIdle());
        const TransferFunction bones = window().scene().tf;
        QVERIFY(window().scene().shading.enabled); // the bone preset lights the volume
        answerNextDialog(QStringLiteral("  My bones "));
        QAction* save = presetAction("vrPresetSaveAction");
        QVERIFY(save);
        save->trigger();
        QCOMPARE(window().statusBar()->currentMessage(), QString("Saved the preset 'My bones'"));
        QVERIFY(QFileInfo::exists(UserPresets::defaultFile()));
        QCOMPARE(box->currentText(), QString("My bones (yours)")); // the saved one is what the box shows
        QVERIFY(presetAction("vrPresetRenameAction")->isEnabled());

        m_window.reset();
        m_window = test::openTinyPhantom({1000, 640});
        QVERIFY(m_window && waitIdle());
        box = window().findChild<QComboBox*>("vrPresetCombo");
        const int mine = box->findText("My bones (yours)");
        QVERIFY2(mine > bone, "the user's presets follow the built-in ones");
        QVERIFY(window().scene().tf != bones);
        QVERIFY(!presetAction("vrPresetDeleteAction")->isEnabled()); // a built-in or custom TF: nothing to delete
        box->setCurrentIndex(mine);
        emit box->activated(mine);
        QCOMPARE(window().scene().tf, bones);
        auto* dock = window().findChild<TransferFunctionDock*>("transferFunctionDock");
        answerNextDialog(QStringLiteral("Bones, mine"));
        presetAction("vrPresetRenameAction")->trigger();
        QCOMPARE(box->currentText(), QString("Bones, mine (yours)"));
        QVERIFY(!dock->renameUserPreset("Bones, mine", " ").isEmpty()); // no empty names
        QCOMPARE(dock->userPresets().presets().size(), 1);
        QCOMPARE(dock->userPresets().presets()[0].shaded, std::optional(true)); // it keeps the scene's lighting
        QTemporaryDir dir;
        const QString exported = dir.filePath("presets.json");
        QVERIFY(dock->exportPresets(exported).isEmpty());
        presetAction("vrPresetDeleteAction")->trigger();
        QCOMPARE(box->findText("Bones, mine (yours)"), -1);
        QCOMPARE(box->currentText(), QString("CT Bone (CT)")); // the TF stays: the built-in it came from
        QCOMPARE(window().scene().tf, bones);
        QVERIFY(dock->importPresets(exported).isEmpty());
        QCOMPARE(window().statusBar()->currentMessage(), QString("Imported 1 preset(s) from %1").arg(exported));
        QVERIFY(box->findText("Bones, mine (yours)") > 0);
        // A file that is not a preset list says so and changes nothing.
        QFile junk(dir.filePath("junk.json"));
        QVERIFY(junk.open(QIODevice::WriteOnly) && junk.write("{\"not\": \"a list\"}") > 0);
        junk.close();
        QVERIFY(dock->importPresets(junk.fileName()).contains("not a preset list"));
        QVERIFY(window().statusBar()->currentMessage().startsWith("Presets: "));
        QCOMPARE(dock->userPresets().presets().size(), 1);
        QVERIFY(dock->deleteUserPreset("Bones, mine").isEmpty());
    }

    void namesAndHistogram() {
        for (const char* name : {"transferFunctionDock", "vrPresetCombo", "tfEditor"}) {
            QWidget* w = window().findChild<QWidget*>(name);
            QVERIFY2(w, name);
            QCOMPARE(w->accessibleName(), QString(name));
        }
        QTRY_VERIFY_WITH_TIMEOUT(!editor()->histogram().counts.empty(), test::WorkstationTimeout);
        QVERIFY(editor()->histogram().maxValue > editor()->histogram().minValue);
        // The window/level ramp shows as the editor's points.
        QCOMPARE(editor()->transferFunction(), window().scene().tf);
    }

    void aPresetChangesBothPassesAndOffersTheLensAStart() {
        auto* dock = window().findChild<TransferFunctionDock*>("transferFunctionDock");
        auto* box = window().findChild<QComboBox*>("vrPresetCombo");
        QVERIFY(dock->presets().size() >= 7);
        const QImage contextBefore = window().controller()->contextImage();
        const QImage frameBefore = window().view()->lastFrame();
        const int bone = box->findText("CT Bone (CT)");
        QVERIFY(bone > 0);
        box->setCurrentIndex(bone);
        emit box->activated(bone);
        const TransferFunction& tf = dock->presets()[bone - 1].tf;
        QCOMPARE(window().scene().tf, tf);
        QVERIFY(waitIdle());
        QTRY_VERIFY_WITH_TIMEOUT(window().controller()->contextImage() != contextBefore, test::WorkstationTimeout);
        QVERIFY(waitIdle());
        const Scene scene = window().scene();
        QVERIFY(!test::sameRegion(window().view()->lastFrame(), frameBefore, *scene.roi));
        QVERIFY(test::sameRegion(window().view()->lastFrame(), test::cpuFrame(scene), *scene.roi));
        auto* lens = window().findChild<LensDock*>("lensDock");
        QCOMPARE(lens->transferFunction(), tf); // the lens is off: its editor starts from the preset
        QVERIFY(!lens->lens());
    }

    void draggingAPointChangesTheFrameAndTheScene() {
        TransferFunctionEditor* e = editor();
        QVERIFY(QTest::qWaitForWindowExposed(e->window()));
        QTRY_VERIFY_WITH_TIMEOUT(e->isVisible(), 5000);
        const QImage before = window().view()->lastFrame();
        const TransferFunction start = window().scene().tf; // the ramp: points at its ends
        QVERIFY(start.opacityPoints().size() >= 2);
        const int last = int(start.opacityPoints().size()) - 1;
        const QPointF from = e->opacityPointPosition(last);
        const QPoint press = from.toPoint();
        const QPoint to = press + QPoint(0, int(e->height() * 0.4)); // lower its opacity
        QTest::mousePress(e, Qt::LeftButton, {}, press);
        QTest::mouseMove(e, press + QPoint(0, 10));
        QTest::mouseRelease(e, Qt::LeftButton, {}, to);
        const TransferFunction edited = window().scene().tf;
        QVERIFY(edited != start);
        QVERIFY(edited.opacityPoints()[size_t(last)].opacity < start.opacityPoints()[size_t(last)].opacity - 0.2);
        QVERIFY(!edited.windowLevel()); // saved as points now
        const QJsonArray saved = window().sceneJson()["tf"].toObject()["opacity"].toArray();
        QCOMPARE(saved.size(), int(edited.opacityPoints().size()));
        QCOMPARE(saved[last].toArray()[1].toDouble(), edited.opacityPoints()[size_t(last)].opacity);
        QVERIFY(waitIdle());
        QTRY_VERIFY_WITH_TIMEOUT(window().view()->lastFrame() != before, test::WorkstationTimeout);
        QVERIFY(waitIdle());
        QVERIFY(test::sameRegion(window().view()->lastFrame(), test::cpuFrame(window().scene()), *window().scene().roi));
    }

    // A CT or MR study the user opens starts on its modality's preset; the
    // phantom keeps the paper's window/level ramp.
    void aStudyOpensOnItsModalitysPreset() {
        QTemporaryDir dir;
        auto* dock = window().findChild<TransferFunctionDock*>("transferFunctionDock");
        QVERIFY(window().scene().tf.windowLevel()); // phantom:tiny
        const std::shared_ptr<const Volume> tiny = window().controller()->volume();
        for (auto [modality, name] : {std::pair{DicomModality::CT, "CT"}, std::pair{DicomModality::MR, "MR"}}) {
            DicomWriteOptions options;
            options.modality = modality;
            const QString folder = dir.filePath(name);
            QVERIFY(QDir().mkpath(folder));
            writeDicomSeries(*tiny, folder.toStdString(), options);
            QSignalSpy loaded(&window(), &MainWindow::volumeLoaded);
            window().openVolume(folder);
            QVERIFY(loaded.wait(test::WorkstationTimeout));
            const std::optional<TransferFunction> preset = dock->defaultFor(name);
            QVERIFY2(preset, name);
            QCOMPARE(window().scene().tf, *preset);
            QCOMPARE(editor()->transferFunction(), *preset);
            QVERIFY(waitIdle());
        }
    }
};

int main(int argc, char** argv) {
    setDefaultSurfaceFormat();
    QApplication app(argc, argv);
    TestTransferFunctionDock test;
    return QTest::qExec(&test, argc, argv);
}
#include "tst_transferfunctiondock.moc"
