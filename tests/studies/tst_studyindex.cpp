// The local study index on series written by the project's DICOM writer:
// what it lists, what a re-scan reads (nothing unchanged), what it forgets.
#include "DicomTestUtil.h"
#include "DicomWriter.h"
#include "StudyTestData.h"
#include "StudyIndex.h"

#include <QDateTime>
#include <QDir>
#include <QFile>
#include <QImage>
#include <QSqlDatabase>
#include <QSqlQuery>
#include <QTemporaryDir>
#include <QTest>

using namespace fovea;

namespace {

const IndexedSeries* bySeriesDescription(const std::vector<IndexedSeries>& all, const QString& d) {
    for (const IndexedSeries& s : all)
        if (s.seriesDescription == d)
            return &s;
    return nullptr;
}

} // namespace

class TestStudyIndex : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;
    QString m_studies, m_database;
    std::vector<std::string> m_ctFiles, m_mrFiles;

  private slots:
    void initTestCase() {
        QVERIFY(m_dir.isValid());
        m_studies = m_dir.filePath("studies");
        m_database = m_dir.filePath("index/studies.sqlite");
        const DicomWriteOptions ct = test::doeCtOptions();
        m_ctFiles =
            writeDicomSeries(test::smallPhantom(12), (m_studies + "/doe/ct").toStdString(), ct);
        const DicomWriteOptions mr = test::roeMrOptions();
        m_mrFiles = writeDicomSeries(test::mrPhantom(8), (m_studies + "/roe").toStdString(), mr);
        QFile junk(m_studies + "/notes.txt");
        QVERIFY(junk.open(QIODevice::WriteOnly));
        junk.write("not an image");
    }

    void indexesAFolder() {
        StudyIndex index(m_database);
        index.addFolder(m_studies);
        QCOMPARE(index.folders(), QStringList{QDir::cleanPath(m_studies)});
        const RescanReport r = index.rescan(m_studies);
        QCOMPARE(r.headersRead, int(m_ctFiles.size() + m_mrFiles.size()) + 1);
        QCOMPARE(r.skipped, 1);
        const auto all = index.series();
        QCOMPARE(all.size(), size_t(2));
        const IndexedSeries* ct = bySeriesDescription(all, "CT venous");
        QVERIFY(ct);
        QCOMPARE(ct->patientName, QString("Doe^Jane"));
        QCOMPARE(ct->patientId, QString("P001"));
        QCOMPARE(ct->patientBirthDate, QString("19700101"));
        QCOMPARE(ct->studyDate, QString("20240315"));
        QCOMPARE(ct->studyDescription, QString("CT abdomen"));
        QCOMPARE(ct->modality, QString("CT"));
        QCOMPARE(ct->images, int(m_ctFiles.size()));
        QCOMPARE(ct->folder, QDir::cleanPath(m_studies + "/doe/ct"));
        const IndexedSeries* mr = bySeriesDescription(all, "MR enhanced");
        QVERIFY(mr);
        QCOMPARE(mr->images, 1);
        QCOMPARE(mr->modality, QString("MR"));
        // The thumbnails show the middle image: a body, not one flat grey.
        for (const IndexedSeries* s : {ct, mr}) {
            const QImage thumb = QImage::fromData(s->thumbnail, "PNG");
            QCOMPARE(thumb.size(), QSize(64, 64));
            int lo = 255, hi = 0;
            for (int y = 0; y < 64; ++y)
                for (int x = 0; x < 64; ++x) {
                    lo = std::min(lo, qGray(thumb.pixel(x, y)));
                    hi = std::max(hi, qGray(thumb.pixel(x, y)));
                }
            QVERIFY2(hi - lo > 100, qPrintable(s->seriesDescription));
        }
    }

    // Unchanged files are not opened again, in this connection or a new one.
    void aRescanOfAnUnchangedFolderReadsNothing() {
        StudyIndex index(m_database);
        const RescanReport r = index.rescan(m_studies);
        QCOMPARE(r.headersRead, 0);
        QCOMPARE(r.unchanged, int(m_ctFiles.size() + m_mrFiles.size()) + 1);
        QCOMPARE(r.removed, 0);
        QCOMPARE(index.series().size(), size_t(2));
    }

    void filters() {
        StudyIndex index(m_database);
        QCOMPARE(index.series({"doe*", {}, {}, {}}).size(), size_t(1));
        QCOMPARE(index.series({"P00?", {}, {}, {}}).size(), size_t(2));
        QCOMPARE(index.series({"P002", {}, {}, {}}).front().seriesDescription,
                 QString("MR enhanced"));
        QCOMPARE(index.series({{}, "20240101", "20241231", {}}).size(), size_t(1));
        QCOMPARE(index.series({{}, {}, "20231231", {}}).front().patientId, QString("P002"));
        QCOMPARE(index.series({{}, {}, {}, "MR"}).size(), size_t(1));
        QVERIFY(index.series({"100%", {}, {}, {}}).empty()); // LIKE's own wildcards are literal
        // What a user types: a substring whatever its case, wildcards kept.
        QCOMPARE(searchPattern(" jane "), QStringLiteral("*jane*"));
        QCOMPARE(searchPattern("Doe*"), QStringLiteral("Doe*"));
        QCOMPARE(searchPattern(""), QString());
        QCOMPARE(index.series({searchPattern("jane"), {}, {}, {}}).size(), size_t(1));
        QCOMPARE(index.series({searchPattern("DOE"), {}, {}, {}}).size(), size_t(1));
        QCOMPARE(index.series({searchPattern("00"), {}, {}, {}}).size(), size_t(2)); // P001 and P002
    }

    void aChangedFileIsReadAgainAndARemovedOneForgotten() {
        StudyIndex index(m_database);
        QFile touched(QString::fromStdString(m_ctFiles[3]));
        QVERIFY(touched.open(QIODevice::ReadWrite));
        QVERIFY(touched.setFileTime(QDateTime::currentDateTime().addSecs(5),
                                    QFileDevice::FileModificationTime));
        touched.close();
        QVERIFY(QFile::remove(QString::fromStdString(m_ctFiles[0])));
        QVERIFY(QFile::remove(QString::fromStdString(m_mrFiles[0])));
        const RescanReport r = index.rescan(m_studies);
        QCOMPARE(r.headersRead, 1);
        QCOMPARE(r.removed, 2);
        const auto all = index.series();
        QCOMPARE(all.size(), size_t(1));
        QCOMPARE(all.front().images, int(m_ctFiles.size()) - 1);
    }

    void aCancelledRescanForgetsNothing() {
        StudyIndex index(m_database);
        QVERIFY(QFile::remove(QString::fromStdString(m_ctFiles[1])));
        const std::atomic<bool> cancel{true};
        const RescanReport r = index.rescan(m_studies, {}, &cancel);
        QVERIFY(r.cancelled);
        QCOMPARE(r.removed, 0);
        QCOMPARE(index.series().front().images, int(m_ctFiles.size()) - 1);
        QCOMPARE(index.rescan(m_studies).removed, 1);
    }

    void removingAFolderForgetsItsSeries() {
        StudyIndex index(m_database);
        index.removeFolder(m_studies);
        QVERIFY(index.folders().isEmpty());
        QVERIFY(index.series().empty());
        QVERIFY_THROWS_EXCEPTION(StudyIndexError,
                                 index.addFolder(m_dir.filePath("no-such-folder")));
    }

    void aDatabaseFromANewerFoveaIsRefused() {
        const QString path = m_dir.filePath("newer.sqlite");
        { StudyIndex index(path); }
        {
            QSqlDatabase d = QSqlDatabase::addDatabase("QSQLITE", "bump");
            d.setDatabaseName(path);
            QVERIFY(d.open());
            QSqlQuery(d).exec("PRAGMA user_version = 99");
            d.close();
        }
        QSqlDatabase::removeDatabase("bump");
        QVERIFY_THROWS_EXCEPTION(StudyIndexError, StudyIndex{path});
    }
};

QTEST_GUILESS_MAIN(TestStudyIndex)
#include "tst_studyindex.moc"
