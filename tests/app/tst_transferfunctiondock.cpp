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
#include <QSignalSpy>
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
    void initTestCase() { QCoreApplication::setOrganizationName("FoveaTests"); }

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
