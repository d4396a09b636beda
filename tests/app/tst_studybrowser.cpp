// The study browser in the real MainWindow under Xvfb: a folder added is
// indexed in the background, the tree shows its patients, studies and
// series with thumbnails, a search narrows it, and a double-click opens the
// series through the load flow; a PACS node set up in the settings page
// (a real Orthanc on 127.0.0.1) is searched, a cancelled retrieve leaves an
// incomplete series, a whole one opens.
#include "DicomTestUtil.h"
#include "DicomWriter.h"
#include "StudyTestData.h"
#include "GuardedApplication.h"
#include "DicomTagsDock.h"
#include "MainWindow.h"
#include "TransferFunctionDock.h"
#include "OrthancPeer.h"
#include "PacsNodesDialog.h"
#include "StudyBrowserDock.h"
#include "VolumeView.h"
#include "WorkstationCheck.h"

#include <QComboBox>
#include <QFile>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSettings>
#include <QSignalSpy>
#include <QTableWidget>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTest>
#include <QTreeWidget>

using namespace fovea;

namespace {

QTreeWidgetItem* findItem(QTreeWidget* tree, const QString& text) {
    const auto items = tree->findItems(text, Qt::MatchExactly | Qt::MatchRecursive, 0);
    return items.isEmpty() ? nullptr : items.front();
}

} // namespace

class TestStudyBrowser : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;

  private slots:
    void initTestCase() {
        QStandardPaths::setTestModeEnabled(true); // the index goes to the test's own data folder
        QCoreApplication::setOrganizationName("FoveaTests");
        QFile::remove(StudyIndex::defaultDatabaseFile()); // nothing from an earlier run
        QDir(StudyBrowserDock::retrievedFolder()).removeRecursively();
        QSettings().remove("pacs");
        test::setProgressiveRefinement(false);
        const DicomWriteOptions ct = test::doeCtOptions();
        writeDicomSeries(test::smallPhantom(12), m_dir.filePath("studies/doe").toStdString(), ct);
        const DicomWriteOptions mr = test::roeMrOptions();
        writeDicomSeries(test::mrPhantom(8), m_dir.filePath("studies/roe").toStdString(), mr);
    }

    void addBrowseAndOpen() {
        MainWindow window;
        window.resize(1400, 900);
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        auto* dock = window.findChild<StudyBrowserDock*>("studyBrowser");
        QVERIFY(dock);
        QCOMPARE(dock->accessibleName(), QString("studyBrowser"));
        dock->show();
        dock->raise();
        QSignalSpy indexed(dock, &StudyBrowserDock::indexed);
        dock->addFolder(m_dir.filePath("studies"));
        QVERIFY(indexed.wait(test::WorkstationTimeout));

        QTreeWidget* tree = dock->tree();
        QCOMPARE(tree->objectName(), QString("studyTree"));
        QCOMPARE(tree->topLevelItemCount(), 2);
        QVERIFY(findItem(tree, "Jane Doe") && findItem(tree, "Richard Roe"));
        QTreeWidgetItem* ct = findItem(tree, "CT venous");
        QVERIFY(ct && findItem(tree, "CT abdomen"));
        QCOMPARE(ct->text(3), QString("12"));
        QCOMPARE(ct->parent()->text(0), QString("CT abdomen"));
        QCOMPARE(ct->parent()->parent()->text(0), QString("Jane Doe"));
        for (QTreeWidgetItem* series : {ct, findItem(tree, "MR enhanced")}) {
            QVERIFY(series);
            const QPixmap thumb = series->icon(0).pixmap(64, 64);
            QVERIFY2(!thumb.isNull(), qPrintable(series->text(0)));
        }
        QVERIFY(window.findChild<QLabel*>("studyStatusLabel")->text().contains("2 patient"));

        auto* search = window.findChild<QLineEdit*>("studySearchEdit");
        QTest::keyClicks(search, "roe*");
        QCOMPARE(tree->topLevelItemCount(), 1);
        search->clear();
        QTest::keyClicks(search, "richard"); // no wildcard: a substring, any case
        QCOMPARE(tree->topLevelItemCount(), 1);
        QVERIFY(findItem(tree, "Richard Roe"));
        search->clear();
        QCOMPARE(tree->topLevelItemCount(), 2);

        ct = findItem(tree, "CT venous");
        tree->scrollToItem(ct);
        QSignalSpy loaded(&window, &MainWindow::volumeLoaded);
        const QPoint at = tree->visualItemRect(ct).center();
        QTest::mouseClick(tree->viewport(), Qt::LeftButton, {}, at);
        QTest::mouseDClick(tree->viewport(), Qt::LeftButton, {}, at);
        QVERIFY(loaded.wait(test::WorkstationTimeout));
        QCOMPARE(window.controller()->volume()->dims().z, int64_t(12));
        // A CT opens on its default preset, lit: a diagnostic first picture.
        QVERIFY(window.scene().shading.enabled);
        QCOMPARE(window.scene().tf, *window.findChild<TransferFunctionDock*>("transferFunctionDock")->defaultFor("CT"));
        // The patient from the header, in the 3-D view's corner and the title.
        QVERIFY2(window.view()->annotations().topLeft.contains("Jane Doe"),
                 qPrintable(window.view()->annotations().topLeft.join(" | ")));
        QVERIFY2(window.windowTitle().startsWith("Fovea — Jane Doe ("), qPrintable(window.windowTitle()));
        // The tag dock lists the crosshair slice's file, searchable.
        auto* tags = window.findChild<DicomTagsDock*>("dicomTagsDock");
        QVERIFY(tags);
        tags->show();
        tags->raise();
        QTRY_VERIFY_WITH_TIMEOUT(!tags->file().isEmpty(), 5000);
        QVERIFY(tags->file().startsWith(m_dir.filePath("studies/doe")));
        auto* tagSearch = tags->findChild<QLineEdit*>("dicomTagSearchEdit");
        QVERIFY(tagSearch);
        tagSearch->setText("patientname");
        int shown = 0;
        for (int i = 0; i < tags->tree()->topLevelItemCount(); ++i)
            if (!tags->tree()->topLevelItem(i)->isHidden()) {
                ++shown;
                QCOMPARE(tags->tree()->topLevelItem(i)->text(0).trimmed(), QStringLiteral("(0010,0010)"));
                QCOMPARE(tags->tree()->topLevelItem(i)->text(3), QStringLiteral("Doe^Jane"));
            }
        QCOMPARE(shown, 1);
        QVERIFY(tags->tree()->topLevelItemCount() > 20);
        QCOMPARE(window.scene().volume, QDir::cleanPath(m_dir.filePath("studies/doe")));
        // The scene names the series, so a saved scene reopens it without asking.
        QCOMPARE(window.sceneJson()["series"].toString(), ct->data(0, Qt::UserRole).toString());
        QVERIFY(test::waitIdle(window));
    }

    void pacsSearchRetrieveOpen() {
        test::OrthancPeer peer("FOVEA", test::freePort());
        QString error;
        QVERIFY2(peer.start(&error), qPrintable(error));
        for (const QString& f : QDir(m_dir.filePath("studies/doe")).entryList(QDir::Files))
            QVERIFY(peer.upload(m_dir.filePath("studies/doe/" + f)));

        MainWindow window;
        window.resize(1400, 900);
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        auto* dock = window.findChild<StudyBrowserDock*>("studyBrowser");
        dock->show();
        dock->raise();

        // The settings page: a node, verified by C-ECHO, kept on OK.
        QTest::mouseClick(window.findChild<QPushButton*>("pacsNodesButton"), Qt::LeftButton);
        auto* dialog = window.findChild<PacsNodesDialog*>("pacsNodesDialog");
        QVERIFY(dialog && QTest::qWaitForWindowExposed(dialog));
        dialog->addNode({"Test PACS", *parsePacsNode(peer.node().toStdString())});
        QSignalSpy echoed(dialog, &PacsNodesDialog::echoFinished);
        dialog->echoRow(0);
        QVERIFY(echoed.wait(30000));
        QVERIFY2(echoed.front().front().toString().contains("answered"),
                 qPrintable(echoed.front().front().toString()));
        dialog->accept();
        auto* source = window.findChild<QComboBox*>("studySourceCombo");
        QCOMPARE(source->count(), 2);

        dock->setSource(1);
        QSignalSpy searched(dock, &StudyBrowserDock::pacsSearched);
        QTest::mouseClick(window.findChild<QPushButton*>("studySearchButton"), Qt::LeftButton);
        QVERIFY(searched.wait(30000));
        QTreeWidgetItem* remote = findItem(dock->tree(), "CT venous");
        QVERIFY(remote);
        QCOMPARE(remote->text(3), QString("12"));

        // Cancelled at once: what arrived stays, marked incomplete in the index.
        QSignalSpy finished(dock, &StudyBrowserDock::retrieveFinished);
        dock->retrieveSeries(remote->data(0, Qt::UserRole).toString());
        dock->cancelRetrieve();
        QVERIFY(finished.wait(60000));
        QCOMPARE(finished.takeFirst().front().toBool(), false);
        dock->setSource(0);
        QVERIFY(findItem(dock->tree(), "CT venous (incomplete)"));

        // Whole: the series opens, voxel for voxel the files Orthanc was given.
        dock->setSource(1);
        QTest::mouseClick(window.findChild<QPushButton*>("studySearchButton"), Qt::LeftButton);
        QVERIFY(searched.wait(30000));
        remote = findItem(dock->tree(), "CT venous");
        QVERIFY(remote);
        dock->tree()->scrollToItem(remote);
        QSignalSpy loaded(&window, &MainWindow::volumeLoaded);
        const QPoint at = dock->tree()->visualItemRect(remote).center();
        QTest::mouseClick(dock->tree()->viewport(), Qt::LeftButton, {}, at);
        QTest::mouseDClick(dock->tree()->viewport(), Qt::LeftButton, {}, at);
        QVERIFY(finished.wait(60000));
        QCOMPARE(finished.takeFirst().front().toBool(), true);
        QVERIFY(loaded.wait(test::WorkstationTimeout));
        const LoadedVolume original = loadVolume(m_dir.filePath("studies/doe"));
        QCOMPARE(test::mappedDifferences(*window.controller()->volume(), *original.volume),
                 int64_t(0));
        QVERIFY(window.scene().volume.startsWith(StudyBrowserDock::retrievedFolder()));
        dock->setSource(0);
        QVERIFY(!findItem(dock->tree(), "CT venous (incomplete)"));
        QVERIFY(test::waitIdle(window));
    }

    // A DICOMweb node typed into the settings page's cells (address, user,
    // password file): verified by a QIDO-RS search, kept with the file's
    // name only (never the password), searched and retrieved by WADO-RS
    // into a series that opens voxel for voxel.
    void dicomWebSearchRetrieveOpen() {
        QSettings().remove("pacs");
        test::OrthancPeer peer("FOVEA", test::freePort());
        peer.enableDicomWeb("bob", "pw-of-bob");
        QString error;
        QVERIFY2(peer.start(&error), qPrintable(error));
        for (const QString& f : QDir(m_dir.filePath("studies/roe")).entryList(QDir::Files))
            QVERIFY(peer.upload(m_dir.filePath("studies/roe/" + f)));
        const QString passwordFile = m_dir.filePath("bob.password");
        QFile pw(passwordFile);
        QVERIFY(pw.open(QIODevice::WriteOnly) && pw.write("pw-of-bob\n") > 0);
        pw.close();

        MainWindow window;
        window.resize(1400, 900);
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        auto* dock = window.findChild<StudyBrowserDock*>("studyBrowser");
        dock->show();
        dock->raise();
        QTest::mouseClick(window.findChild<QPushButton*>("pacsNodesButton"), Qt::LeftButton);
        auto* dialog = window.findChild<PacsNodesDialog*>("pacsNodesDialog");
        QVERIFY(dialog && QTest::qWaitForWindowExposed(dialog));
        QTest::mouseClick(dialog->findChild<QPushButton*>("pacsAddNodeButton"), Qt::LeftButton);
        auto* table = dialog->findChild<QTableWidget*>("pacsNodeTable");
        QCOMPARE(table->rowCount(), 1);
        table->item(0, 0)->setText("Cloud");
        table->item(0, 1)->setText(peer.webNode());
        table->item(0, 2)->setText("bob");
        table->item(0, 3)->setText(passwordFile);
        QSignalSpy echoed(dialog, &PacsNodesDialog::echoFinished);
        dialog->echoRow(0);
        QVERIFY(echoed.wait(30000));
        QVERIFY2(echoed.front().front().toString().contains("answered a DICOMweb search"),
                 qPrintable(echoed.front().front().toString()));
        dialog->accept();
        QSettings settings;
        settings.sync();
        {
            QFile file(settings.fileName());
            QVERIFY(file.open(QIODevice::ReadOnly));
            const QByteArray text = file.readAll();
            QVERIFY(text.contains("bob.password") && !text.contains("pw-of-bob"));
        }
        dock->setSource(1);
        QSignalSpy searched(dock, &StudyBrowserDock::pacsSearched);
        QTest::mouseClick(window.findChild<QPushButton*>("studySearchButton"), Qt::LeftButton);
        QVERIFY(searched.wait(30000));
        QTreeWidgetItem* remote = findItem(dock->tree(), "MR enhanced");
        QVERIFY(remote);
        QSignalSpy finished(dock, &StudyBrowserDock::retrieveFinished);
        QSignalSpy loaded(&window, &MainWindow::volumeLoaded);
        dock->tree()->scrollToItem(remote);
        const QPoint at = dock->tree()->visualItemRect(remote).center();
        QTest::mouseClick(dock->tree()->viewport(), Qt::LeftButton, {}, at);
        QTest::mouseDClick(dock->tree()->viewport(), Qt::LeftButton, {}, at);
        QVERIFY(finished.wait(60000));
        QCOMPARE(finished.takeFirst().front().toBool(), true);
        QVERIFY(loaded.wait(test::WorkstationTimeout));
        const LoadedVolume original = loadVolume(m_dir.filePath("studies/roe"));
        QCOMPARE(test::mappedDifferences(*window.controller()->volume(), *original.volume), int64_t(0));
        QVERIFY(test::waitIdle(window));
        QSettings().remove("pacs");
    }
};

int main(int argc, char** argv) {
    setDefaultSurfaceFormat();
    GuardedApplication app(argc, argv);
    TestStudyBrowser test;
    return QTest::qExec(&test, argc, argv);
}
#include "tst_studybrowser.moc"
