// The tag list of one file (the tag dock's): a DCMTK-written CT's patient,
// meta header and pixel data (left on disk), sequences' items one level in,
// and hostile files refused with the header scan's reasons.
#include "DicomBytes.h"
#include "DicomTags.h"
#include "DicomTestUtil.h"
#include "DicomWriter.h"

#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QTemporaryDir>
#include <QTest>
#include <sys/stat.h>

using namespace fovea;
using test::DicomBytes;

namespace {

// The row of `tag` (a row with an empty tag when there is none).
DicomTagRow find(const DicomTagList& list, const std::string& tag) {
    for (const DicomTagRow& row : list.rows)
        if (row.tag == tag)
            return row;
    return {};
}

} // namespace

class TestDicomTags : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;

    QString save(const QByteArray& bytes, const QString& name) {
        const QString path = m_dir.filePath(name);
        QFile f(path);
        if (!f.open(QIODevice::WriteOnly) || f.write(bytes) != bytes.size())
            qFatal("cannot write %s", qPrintable(path));
        return path;
    }

  private slots:
    void aWrittenCtListsItsPatientAndLeavesThePixelsOnDisk() {
        DicomWriteOptions options;
        options.patientName = "Doe^Jane";
        options.patientId = "P001";
        const auto files =
            writeDicomSeries(test::smallPhantom(2), m_dir.filePath("ct").toStdString(), options);
        QVERIFY(!files.empty());
        const DicomTagList tags = readDicomTags(files.front());
        QVERIFY2(tags.error.empty(), tags.error.c_str());
        QVERIFY(!tags.truncated);
        QCOMPARE(QString::fromStdString(tags.rows.front().tag).left(5),
                 QStringLiteral("(0002")); // the meta header first
        const DicomTagRow name = find(tags, "(0010,0010)");
        QCOMPARE(name.value, std::string("Doe^Jane"));
        QCOMPARE(name.vr, std::string("PN"));
        QCOMPARE(name.name, std::string("PatientName"));
        QCOMPARE(name.depth, 0);
        QCOMPARE(find(tags, "(0010,0020)").value, std::string("P001"));
        const DicomTagRow pixels = find(tags, "(7fe0,0010)");
        QVERIFY2(pixels.value.find("bytes)") != std::string::npos, pixels.value.c_str());
    }

    // A sequence's elements are listed one level in, after it.
    void sequencesIndentTheirItems() {
        DicomBytes b = DicomBytes::fileStart();
        b.str(0x0008, 0x0016, "UI", "1.2.840.10008.5.1.4.1.1.2");
        b.header(0x0008, 0x1115, "SQ", 0xFFFFFFFF);
        b.raw(QByteArray("\xFE\xFF\x00\xE0\xFF\xFF\xFF\xFF", 8)); // an item of undefined length
        b.str(0x0008, 0x1150, "UI", "1.2.3");
        b.raw(QByteArray("\xFE\xFF\x0D\xE0\x00\x00\x00\x00", 8)); // item end
        b.raw(QByteArray("\xFE\xFF\xDD\xE0\x00\x00\x00\x00", 8)); // sequence end
        b.str(0x0010, 0x0010, "PN", "Roe^Richard");
        const DicomTagList tags = readDicomTags(save(b.bytes(), "sequence.dcm").toStdString());
        QVERIFY2(tags.error.empty(), tags.error.c_str());
        QCOMPARE(find(tags, "(0008,1115)").depth, 0);
        QCOMPARE(find(tags, "(0008,1150)").depth, 1);
        QCOMPARE(find(tags, "(0008,1150)").value, std::string("1.2.3"));
        QCOMPARE(find(tags, "(0010,0010)").depth, 0);
    }

    void hostileFilesAreRefusedWithAReason() {
        DicomBytes deep = DicomBytes::fileStart();
        deep.str(0x0008, 0x0016, "UI", "1.2.840.10008.5.1.4.1.1.2");
        for (int i = 0; i < 10000; ++i) {
            deep.header(0x0008, 0x1115, "SQ", 0xFFFFFFFF);
            deep.raw(QByteArray("\xFE\xFF\x00\xE0\xFF\xFF\xFF\xFF", 8));
        }
        const DicomTagList nested = readDicomTags(save(deep.bytes(), "deep.dcm").toStdString());
        QCOMPARE(nested.error, std::string("sequences nested deeper than 32 levels"));
        QVERIFY(nested.rows.empty());
        QVERIFY(!readDicomTags(save("not DICOM at all", "text.dcm").toStdString()).error.empty());
        QVERIFY(!readDicomTags(m_dir.filePath("missing.dcm").toStdString()).error.empty());
        const QString fifo = m_dir.filePath("fifo.dcm");
        QCOMPARE(mkfifo(fifo.toLocal8Bit().constData(), 0600), 0);
        QElapsedTimer timer;
        timer.start();
        QVERIFY(!readDicomTags(fifo.toStdString()).error.empty());
        QVERIFY(timer.elapsed() < 1000);
    }
};

QTEST_APPLESS_MAIN(TestDicomTags)
#include "tst_dicomtags.moc"
