// File → Export in the real MainWindow under Xvfb: the 3-D view rendered
// offline on the CPU at a larger size is the CPU pass's frame of the same
// camera, byte for byte; a DICOM Secondary Capture joins the open series'
// patient and study; a phantom has no study to join; a long export can be
// cancelled; the dialog writes what it is given.
#include "CpuSceneRenderer.h"
#include "DicomTags.h"
#include "DicomWriter.h"
#include "ExportDialog.h"
#include "ImageCheck.h"
#include "MainWindow.h"
#include "OrthancPeer.h"
#include "PacsClient.h"
#include "PacsSettings.h"
#include "SliceView.h"
#include "StudyTestData.h"
#include "ViewArea.h"
#include "VolumeView.h"
#include "WorkstationCheck.h"

#include <QApplication>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QLineEdit>
#include <QMessageBox>
#include <QProgressDialog>
#include <QSignalSpy>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <functional>

using namespace fovea;

namespace {

// Calls `act` on the first top-level widget of type W once it is shown
// (polled: a modal dialog's own event loop runs the timer).
template <typename W> void whenShown(QObject* context, std::function<void(W*)> act) {
    auto* timer = new QTimer(context);
    QObject::connect(timer, &QTimer::timeout, context, [timer, act] {
        for (QWidget* w : QApplication::topLevelWidgets())
            if (auto* found = qobject_cast<W*>(w); found && found->isVisible()) {
                timer->deleteLater();
                timer->stop();
                act(found);
                return;
            }
    });
    timer->start(10);
}

QString tagValue(const DicomTagList& tags, const char* tag) {
    for (const DicomTagRow& row : tags.rows)
        if (row.tag == tag)
            return QString::fromStdString(row.value);
    return {};
}

} // namespace

class TestExport : public QObject {
    Q_OBJECT
    std::unique_ptr<MainWindow> m_window;
    QTemporaryDir m_dir;

    MainWindow& window() { return *m_window; }
    QString file(const char* name) const { return QDir(m_dir.path()).filePath(name); }

  private slots:
    void initTestCase() { QCoreApplication::setOrganizationName("FoveaTests"); }

    void init() {
        m_window = test::openTinyPhantom({900, 600});
        QVERIFY(m_window);
        QVERIFY(test::waitIdle(*m_window));
    }
    void cleanup() { m_window.reset(); }

    void theViewAtTwiceItsSizeIsTheCpuFrameOfTheSameCamera() {
        ExportRequest request;
        request.path = file("twice.png");
        request.scale = 2;
        QCOMPARE(window().exportView(request), QString());
        const QImage written(request.path);
        const Scene scene = window().scene();
        QCOMPARE(written.size(), QSize(scene.viewportWidth * 2, scene.viewportHeight * 2));
        Scene big = scene;
        big.camera = sceneCamera(scene, *window().controller()->volume());
        big.viewportWidth *= 2;
        big.viewportHeight *= 2;
        CpuSceneRenderer cpu(window().controller()->volume());
        const QImage expected = cpu.render(big).image.convertToFormat(QImage::Format_RGB888);
        QCOMPARE(written.convertToFormat(QImage::Format_RGB888), expected);
    }

    void burnedInTextIsInThePixelsOnlyWhenAsked() {
        ExportRequest plain;
        plain.path = file("plain.png");
        ExportRequest burned = plain;
        burned.path = file("burned.png");
        burned.burnedInAnnotation = true;
        QCOMPARE(window().exportView(plain), QString());
        QCOMPARE(window().exportView(burned), QString());
        const QImage a(plain.path), b(burned.path);
        QCOMPARE(a.size(), b.size());
        QVERIFY(a.copy(0, 0, a.width() / 3, a.height() / 6) !=
                b.copy(0, 0, b.width() / 3, b.height() / 6));
    }

    void aSecondaryCaptureJoinsTheOpenSeries() {
        const QString folder = file("ct");
        QVERIFY(QDir().mkpath(folder));
        writeDicomSeries(*window().controller()->volume(), folder.toStdString(),
                         test::doeCtOptions());
        QSignalSpy loaded(&window(), &MainWindow::volumeLoaded);
        window().openVolume(folder);
        QVERIFY(loaded.wait(test::WorkstationTimeout));
        QVERIFY(test::waitIdle(window()));
        ExportRequest request;
        request.path = file("capture.dcm");
        QCOMPARE(window().exportView(request), QString());
        const DicomTagList tags = readDicomTags(request.path.toStdString());
        QVERIFY2(tags.error.empty(), tags.error.c_str());
        QCOMPARE(tagValue(tags, "(0008,0016)"),
                 QString("1.2.840.10008.5.1.4.1.1.7")); // Secondary Capture
        QCOMPARE(tagValue(tags, "(0010,0010)"), QString("Doe^Jane"));
        QCOMPARE(tagValue(tags, "(0028,0004)"), QString("RGB"));
        QVERIFY(tagValue(tags, "(0008,2111)").startsWith("Fovea volume rendering"));
    }

    // A capture sent to a configured PACS node (a real Orthanc) lands in
    // the open series' study there.
    void aCaptureIsSentToThePacs() {
        test::OrthancPeer peer("FOVEA", test::freePort());
        QString why;
        QVERIFY2(peer.start(&why), qPrintable(why));
        PacsPreferences pacs = loadPacsPreferences();
        pacs.nodes = {{"Test PACS", *parsePacsNode(peer.node().toStdString())}};
        savePacsPreferences(pacs);
        const QString folder = file("sent-ct");
        QVERIFY(QDir().mkpath(folder));
        writeDicomSeries(*window().controller()->volume(), folder.toStdString(),
                         test::doeCtOptions());
        QSignalSpy loaded(&window(), &MainWindow::volumeLoaded);
        window().openVolume(folder);
        QVERIFY(loaded.wait(test::WorkstationTimeout));
        QVERIFY(test::waitIdle(window()));
        ExportRequest request;
        request.path = file("sent.dcm");
        request.sendTo = "Test PACS";
        QCOMPARE(window().exportView(request), QString());
        QCOMPARE(window().statusBar()->currentMessage(),
                 QString("Exported %1 and sent it to Test PACS").arg(request.path));
        const std::vector<DicomRecord> series =
            find(*parsePacsNode(peer.node().toStdString()), pacs.clientSettings(),
                 QueryLevel::Series, QueryFilter{"", "", test::doeCtOptions().studyUid, "", ""});
        QCOMPARE(series.size(), size_t(1));
        QCOMPARE(series.front().at("Modality"), std::string("OT"));
        request.sendTo = "No such node";
        QVERIFY(window().exportView(request).contains("there is no PACS node 'No such node'"));
        savePacsPreferences({});
    }

    // An orbit of the view as one Multi-frame capture, then a movie of two
    // keyframes (File → Add Movie Keyframe, the view turned between them)
    // as a series of single-frame captures sent to a real Orthanc; the
    // dialog offers the keyframe movie once two are added.
    void moviesOfTheViewAndOfKeyframes() {
        test::OrthancPeer peer("FOVEA", test::freePort());
        QString why;
        QVERIFY2(peer.start(&why), qPrintable(why));
        PacsPreferences pacs = loadPacsPreferences();
        pacs.nodes = {{"Test PACS", *parsePacsNode(peer.node().toStdString())}};
        savePacsPreferences(pacs);
        const QString folder = file("movie-ct");
        QVERIFY(QDir().mkpath(folder));
        writeDicomSeries(*window().controller()->volume(), folder.toStdString(),
                         test::doeCtOptions());
        QSignalSpy loaded(&window(), &MainWindow::volumeLoaded);
        window().openVolume(folder);
        QVERIFY(loaded.wait(test::WorkstationTimeout));
        QVERIFY(test::waitIdle(window()));

        ExportRequest orbit;
        orbit.movie = MovieKind::Orbit;
        orbit.frames = 4;
        orbit.path = file("orbit.dcm");
        QCOMPARE(window().exportView(orbit), QString());
        const DicomTagList tags = readDicomTags(orbit.path.toStdString());
        QVERIFY2(tags.error.empty(), tags.error.c_str());
        QCOMPARE(tagValue(tags, "(0008,0016)"),
                 QString("1.2.840.10008.5.1.4.1.1.7.4")); // Multi-frame True Color SC
        QCOMPARE(tagValue(tags, "(0028,0008)"), QString("4"));

        ExportRequest refused;
        refused.movie = MovieKind::Keyframes;
        refused.path = file("keys.mp4");
        QVERIFY(window().exportView(refused).contains("needs two keyframes"));
        QAction* add = window().findChild<QAction*>("movieKeyframeAction");
        QVERIFY(add);
        add->trigger();
        window().showStandardView(StandardView::Left);
        QVERIFY(test::waitIdle(window()));
        add->trigger();
        QCOMPARE(window().movieKeyframes().size(), size_t(2));
        QVERIFY(window().movieKeyframes()[0].camera != window().movieKeyframes()[1].camera);

        bool offered = false;
        whenShown<ExportDialog>(this, [&offered](ExportDialog* dialog) {
            if (auto* source = dialog->findChild<QComboBox*>("exportSourceCombo"))
                offered = source->findText("3-D view: movie of the 2 keyframes") >= 0;
            dialog->reject();
        });
        window().findChild<QAction*>("exportAction")->trigger();
        QVERIFY(offered);

        ExportRequest keys;
        keys.movie = MovieKind::Keyframes;
        keys.frames = 3;
        keys.path = file("keys-series");
        keys.sendTo = "Test PACS";
        QCOMPARE(window().exportView(keys), QString());
        QCOMPARE(QDir(keys.path).entryList(QDir::Files).size(), 3);
        QCOMPARE(window().statusBar()->currentMessage(),
                 QString("Exported %1 and sent it to Test PACS").arg(keys.path));
        const std::vector<DicomRecord> series =
            find(*parsePacsNode(peer.node().toStdString()), pacs.clientSettings(),
                 QueryLevel::Series, QueryFilter{"", "", test::doeCtOptions().studyUid, "", ""});
        QCOMPARE(series.size(), size_t(1));
        QCOMPARE(series.front().at("Modality"), std::string("OT"));
        window().findChild<QAction*>("movieClearKeyframesAction")->trigger();
        QVERIFY(window().movieKeyframes().empty());
        savePacsPreferences({});
    }

    // A slice view at 2× is resliced from the volume at half the pixel:
    // twice the size, and shrunk back it is the slice as shown.
    void aSliceViewExportsAtTwiceItsPixels() {
        window().viewArea()->setSliceLayout(true);
        QVERIFY(test::waitIdle(window()));
        QTest::qWait(200); // the slice views lay out and paint
        const QImage shown = window().viewArea()->sliceView(SliceOrientation::Axial)->sliceImage();
        ExportRequest request;
        request.slice = SliceOrientation::Axial;
        request.scale = 2;
        request.path = file("axial-2x.png");
        QCOMPARE(window().exportView(request), QString());
        const QImage written(request.path);
        QCOMPARE(written.size(), shown.size() * 2);
        const QImage back = written.scaled(shown.size(), Qt::IgnoreAspectRatio, Qt::SmoothTransformation);
        const double db = test::psnr(back.convertToFormat(QImage::Format_RGB888),
                                     shown.convertToFormat(QImage::Format_RGB888));
        qInfo("the 2x slice shrunk back against the shown slice: %.1f dB", db);
        QVERIFY2(db >= 25, qPrintable(QString::number(db)));
        window().viewArea()->setSliceLayout(false);
    }

    void aPhantomHasNoStudyToJoin() {
        ExportRequest request;
        request.path = file("phantom.dcm");
        const QString error = window().exportView(request);
        QVERIFY2(error.contains("is not a DICOM series"), qPrintable(error));
        QVERIFY(!QFile::exists(request.path));
    }

    void aLongExportCanBeCancelled() {
        ExportRequest request;
        request.path = file("cancelled.png");
        request.scale = 4;
        request.raysPerPixel = 16;
        whenShown<QProgressDialog>(this, [](QProgressDialog* progress) {
            QCOMPARE(progress->objectName(), QString("exportProgressDialog"));
            progress->cancel();
        });
        QCOMPARE(window().exportView(request), QString("the export was cancelled"));
        QVERIFY(!QFile::exists(request.path));
        QVERIFY(test::waitIdle(window())); // the workstation goes on
    }

    void theDialogWritesWhatItIsGiven() {
        QStringList missing;
        whenShown<ExportDialog>(this, [this, &missing](ExportDialog* dialog) {
            for (const char* name :
                 {"exportSourceCombo", "exportPathEdit", "exportScaleCombo", "exportRaysCombo",
                  "exportFramesSpin", "exportAnnotationsCheckBox", "exportSizeLabel",
                  "exportButtons"})
                if (QWidget* w = dialog->findChild<QWidget*>(name);
                    !w || w->accessibleName() != name)
                    missing << name;
            if (auto* path = dialog->findChild<QLineEdit*>("exportPathEdit"))
                path->setText(file("dialog.tif"));
            if (auto* scale = dialog->findChild<QComboBox*>("exportScaleCombo"))
                scale->setCurrentIndex(scale->findData(2));
            dialog->accept(); // always: the test must not hang on a missing widget
        });
        QString warning; // an export that fails says so in a message box: read and closed, not
                         // waited on
        whenShown<QMessageBox>(this, [&warning](QMessageBox* box) {
            warning = box->text();
            box->reject();
        });
        QAction* action = window().findChild<QAction*>("exportAction");
        QVERIFY(action);
        action->trigger();
        QVERIFY2(missing.isEmpty(), qPrintable(missing.join(", ")));
        QVERIFY2(warning.isEmpty(), qPrintable(warning));
        const QImage written(file("dialog.tif"));
        QCOMPARE(written.size(),
                 QSize(window().scene().viewportWidth * 2, window().scene().viewportHeight * 2));
    }
};

int main(int argc, char** argv) {
    setDefaultSurfaceFormat();
    QApplication app(argc, argv);
    TestExport test;
    return QTest::qExec(&test, argc, argv);
}
#include "tst_export.moc"
