// File → Open as a flow: the series chooser for a folder with two series,
// loading in the background, cancelling (nothing left running or leaked: this
// suite runs with LeakSanitizer on), plain-words failures, phantoms and NRRD.
#include "DicomWriter.h"
#include "OpenVolumeFlow.h"
#include "Phantom.h"

#include <QApplication>
#include <QDialog>
#include <QDialogButtonBox>
#include <QFile>
#include <QProgressDialog>
#include <QPushButton>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>
#include <QThreadPool>
#include <QTreeWidget>

#include <algorithm>

using namespace fovea;

namespace {

const QString BigUid = "1.2.826.0.1.3680043.9.9999.310";
const QString SmallUid = "1.2.826.0.1.3680043.9.9999.320";

// The tiny phantom cut to `slices` slices, so that the suite stays fast under ASan.
Volume smallPhantom(int64_t slices) {
    static const Volume tiny = makePhantom(PhantomSize::Tiny);
    Volume v(Dims{tiny.dims().x, tiny.dims().y, slices});
    std::copy(tiny.data(), tiny.data() + v.voxelCount(), v.data());
    v.spacing = tiny.spacing;
    v.origin = tiny.origin;
    v.direction = tiny.direction;
    return v;
}

void writeFile(const QString& path, const QByteArray& bytes) {
    QFile file(path);
    QVERIFY(file.open(QIODevice::WriteOnly));
    QCOMPARE(file.write(bytes), qint64(bytes.size()));
}

// A 4×3×2 int16 NRRD, written by hand: voxel i holds 10·i − 100.
QByteArray smallNrrd() {
    QByteArray bytes = "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 3 2\nspace: left-posterior-superior\n"
                       "space directions: (0.5,0,0) (0,0.5,0) (0,0,2)\nspace origin: (1,2,3)\n"
                       "endian: little\nencoding: raw\n\n";
    for (int i = 0; i < 24; ++i) {
        const int value = 10 * i - 100;
        bytes.append(char(value & 0xff));
        bytes.append(char((value >> 8) & 0xff));
    }
    return bytes;
}

struct Spies {
    explicit Spies(OpenVolumeFlow& flow)
        : loaded(&flow, &OpenVolumeFlow::loaded), failed(&flow, &OpenVolumeFlow::failed),
          cancelled(&flow, &OpenVolumeFlow::cancelled), chooser(&flow, &OpenVolumeFlow::seriesChooserShown),
          progress(&flow, &OpenVolumeFlow::progressChanged) {}
    int outcomes() const { return int(loaded.count() + failed.count() + cancelled.count()); }
    LoadedVolume volume() const { return loaded.last().first().value<LoadedVolume>(); }
    QString message() const { return failed.last().first().toString(); }

    QSignalSpy loaded, failed, cancelled, chooser, progress;
};

} // namespace

class TestOpenVolumeFlow : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;
    QString m_series; // a 16-slice series, an 8-slice one in a subfolder, and a text file

    QString path(const QString& name) const { return m_dir.filePath(name); }

    // A load whose outcome came; the flow idle and its dialogs gone.
    static void expectIdle(QWidget& parent, OpenVolumeFlow& flow) {
        QVERIFY(!flow.isBusy());
        QCoreApplication::sendPostedEvents(nullptr, QEvent::DeferredDelete);
        QVERIFY(!parent.findChild<QProgressDialog*>("loadProgressDialog"));
        QVERIFY(!parent.findChild<QDialog*>("seriesChooserDialog"));
    }

  private slots:
    void initTestCase() {
        QVERIFY(m_dir.isValid());
        m_series = path("two-series");
        DicomWriteOptions big;
        big.seriesUid = BigUid.toStdString();
        big.description = "big";
        writeDicomSeries(smallPhantom(16), m_series.toStdString(), big);
        DicomWriteOptions small;
        small.seriesUid = SmallUid.toStdString();
        small.description = "small";
        small.fileNamePrefix = "small";
        small.seriesNumber = 2;
        writeDicomSeries(smallPhantom(8), (m_series + "/sub").toStdString(), small);
        writeFile(m_series + "/notes.txt", "not an image\n");
        writeFile(path("small.nrrd"), smallNrrd());
        writeFile(path("broken.nrrd"), "NRRD0004\ntype: short\nsizes: 4 oops\n\n");
        QDir().mkpath(path("no-images"));
        writeFile(path("no-images/readme.txt"), "nothing to see\n");
    }

    void cleanup() {
        QCoreApplication::sendPostedEvents(nullptr, QEvent::DeferredDelete);
        QThreadPool::globalInstance()->waitForDone();
    }

    void chooserListsBothSeriesAndLoadsThePick() {
        QWidget parent;
        OpenVolumeFlow flow(&parent);
        Spies spies(flow);
        flow.open(m_series);
        QVERIFY(spies.chooser.wait(60000));
        auto* dialog = parent.findChild<QDialog*>("seriesChooserDialog");
        QVERIFY(dialog);
        QCOMPARE(dialog->accessibleName(), QString("seriesChooserDialog"));
        auto* list = dialog->findChild<QTreeWidget*>("seriesList");
        QVERIFY(list);
        QCOMPARE(list->topLevelItemCount(), 2);
        QStringList uids;
        for (int i = 0; i < 2; ++i)
            uids << list->topLevelItem(i)->text(0);
        uids.sort();
        QCOMPARE(uids, QStringList({BigUid, SmallUid}));
        // The default is the series with the most slices, as `fovea info` loads.
        QTreeWidgetItem* current = list->currentItem();
        QVERIFY(current);
        QCOMPARE(current->text(0), BigUid);
        QCOMPARE(current->text(1), QString("CT"));
        QCOMPARE(current->text(2), QString("big"));
        QCOMPARE(current->text(3), QString("64×64×16"));
        QCOMPARE(current->text(4), QString("16"));
        QCOMPARE(spies.outcomes(), 0);

        for (int i = 0; i < 2; ++i)
            if (list->topLevelItem(i)->text(0) == SmallUid)
                list->setCurrentItem(list->topLevelItem(i));
        dialog->findChild<QDialogButtonBox*>("seriesChooserButtons")->button(QDialogButtonBox::Ok)->click();
        QVERIFY(spies.loaded.wait(60000));
        QCOMPARE(spies.outcomes(), 1);
        QCOMPARE(spies.volume().volume->dims(), (Dims{64, 64, 8}));
        QCOMPARE(spies.volume().seriesUid, SmallUid);
        QCOMPARE(spies.loaded.last().at(1).toString(), m_series);
        expectIdle(parent, flow);
    }

    void cancellingTheChooserCancels() {
        QWidget parent;
        OpenVolumeFlow flow(&parent);
        Spies spies(flow);
        flow.open(m_series);
        QVERIFY(spies.chooser.wait(60000));
        parent.findChild<QDialogButtonBox*>("seriesChooserButtons")->button(QDialogButtonBox::Cancel)->click();
        QCOMPARE(spies.cancelled.count(), 1);
        QCOMPARE(spies.outcomes(), 1);
        expectIdle(parent, flow);
    }

    void autoPickLoadsTheNamedSeriesWithoutAsking() {
        QWidget parent;
        OpenVolumeFlow flow(&parent);
        flow.setProperty("autoSeriesUid", SmallUid);
        Spies spies(flow);
        flow.open(m_series);
        QVERIFY(spies.loaded.wait(60000));
        QCOMPARE(spies.chooser.count(), 0);
        QCOMPARE(spies.volume().seriesUid, SmallUid);
        QCOMPARE(spies.volume().volume->dims().z, int64_t(8));
        // The last progress report: every slice of the series decoded.
        QVERIFY(!spies.progress.isEmpty());
        QCOMPARE(spies.progress.last().at(0).toLongLong(), qint64(8));
        QCOMPARE(spies.progress.last().at(1).toLongLong(), qint64(8));
        expectIdle(parent, flow);

        flow.setAutoSeriesUid("1.2.3.4.5");
        flow.open(m_series);
        QVERIFY(spies.failed.wait(60000));
        QVERIFY2(spies.message().contains("no series with UID 1.2.3.4.5"), qPrintable(spies.message()));
        QVERIFY(spies.message().contains(m_series));
    }

    void aSingleSeriesLoadsWithoutAsking() {
        QWidget parent;
        OpenVolumeFlow flow(&parent);
        Spies spies(flow);
        flow.open(m_series + "/sub");
        QVERIFY(spies.loaded.wait(60000));
        QCOMPARE(spies.chooser.count(), 0);
        QCOMPARE(spies.volume().seriesUid, SmallUid);
    }

    void cancellingDuringTheLoadStopsIt() {
        QWidget parent;
        OpenVolumeFlow flow(&parent);
        Spies spies(flow);
        flow.open("phantom:cenovix"); // seconds under ASan: long enough to cancel
        QTest::qWait(50);
        auto* progress = parent.findChild<QProgressDialog*>("loadProgressDialog");
        QVERIFY(progress);
        QCOMPARE(progress->accessibleName(), QString("loadProgressDialog"));
        auto* cancelButton = progress->findChild<QPushButton*>();
        QVERIFY(cancelButton);
        cancelButton->click(); // QProgressDialog::cancel() alone emits nothing
        QVERIFY(spies.cancelled.count() == 1 || spies.cancelled.wait(60000));
        QCOMPARE(spies.outcomes(), 1);
        expectIdle(parent, flow);
        // The load itself has returned (its pool thread may still be winding down).
        QVERIFY(QThreadPool::globalInstance()->waitForDone(5000));
    }

    void openingAgainCancelsTheRunningLoad() {
        QWidget parent;
        OpenVolumeFlow flow(&parent);
        Spies spies(flow);
        flow.open("phantom:cenovix");
        QTest::qWait(20);
        flow.open("phantom:tiny");
        QCOMPARE(spies.cancelled.count(), 1);
        QVERIFY(spies.loaded.wait(60000));
        QCOMPARE(spies.loaded.last().at(1).toString(), QString("phantom:tiny"));
        QCOMPARE(spies.outcomes(), 2);
    }

    void destroyingTheFlowMidLoadIsQuiet() {
        QWidget parent;
        auto* flow = new OpenVolumeFlow(&parent);
        Spies spies(*flow);
        flow->open("phantom:cenovix");
        QTest::qWait(20);
        delete flow;
        QCOMPARE(spies.outcomes(), 0);
        QCoreApplication::sendPostedEvents(nullptr, QEvent::DeferredDelete);
        QVERIFY(!parent.findChild<QProgressDialog*>());
    }

    void brokenInputFailsInPlainWords_data() {
        QTest::addColumn<QString>("input");
        QTest::addColumn<QString>("named"); // what the message must name
        QTest::newRow("broken NRRD") << path("broken.nrrd") << QString("broken.nrrd");
        QTest::newRow("missing file") << path("gone.mha") << path("gone.mha");
        QTest::newRow("folder without images") << path("no-images") << path("no-images");
        QTest::newRow("unknown phantom") << QString("phantom:nope") << QString("nope");
    }

    void brokenInputFailsInPlainWords() {
        QFETCH(QString, input);
        QFETCH(QString, named);
        QWidget parent;
        OpenVolumeFlow flow(&parent);
        Spies spies(flow);
        flow.open(input);
        QVERIFY(spies.failed.wait(60000));
        QCOMPARE(spies.outcomes(), 1);
        const QString message = spies.message();
        QVERIFY2(message.contains(named), qPrintable(message));
        QVERIFY2(!message.contains('\n'), qPrintable(message));
        QVERIFY(message.size() > named.size() + 5); // says what is wrong, too
        expectIdle(parent, flow);
    }

    void phantomLoads() {
        QWidget parent;
        OpenVolumeFlow flow(&parent);
        Spies spies(flow);
        flow.open("phantom:tiny");
        QVERIFY(spies.loaded.wait(60000));
        QCOMPARE(spies.volume().volume->dims(), (Dims{64, 64, 64}));
        QVERIFY(spies.volume().seriesUid.isEmpty());
        expectIdle(parent, flow);
    }

    void nrrdLoads() {
        QWidget parent;
        OpenVolumeFlow flow(&parent);
        Spies spies(flow);
        flow.open(path("small.nrrd"));
        QVERIFY(spies.loaded.wait(60000));
        const Volume& v = *spies.volume().volume;
        QCOMPARE(v.dims(), (Dims{4, 3, 2}));
        QCOMPARE(v.spacing.z, 2.0);
        QCOMPARE(v.origin.y, 2.0);
        QCOMPARE(v.valueMap.toValue(v.at(3, 2, 1)), 10.0 * 23 - 100);
        QCOMPARE(spies.loaded.last().at(1).toString(), path("small.nrrd"));
    }

    void worksWithoutADialogParent() {
        OpenVolumeFlow flow;
        Spies spies(flow);
        flow.open("phantom:tiny");
        QVERIFY(spies.loaded.wait(60000));
        QVERIFY(!flow.progressDialog());
    }
};

QTEST_MAIN(TestOpenVolumeFlow)
#include "tst_openvolumeflow.moc"
