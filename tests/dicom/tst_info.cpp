// `fovea info` run as a process: the JSON keys of DESIGN.md, which series is
// loaded, exit codes 0/1/2, one line on stderr, no display needed.
#include "DicomTestUtil.h"
#include "DicomWriter.h"

#include <QDir>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>

using namespace fovea;
using namespace fovea::test;

class TestInfo : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;
    QString m_series; // a 16-slice and an 8-slice series and a stray text file
    Volume m_big;

    struct Run {
        int code;
        QJsonObject json;
        QByteArray out, err;
    };

    static Run info(const QStringList& args) {
        QProcess p;
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.remove("DISPLAY");
        env.remove("WAYLAND_DISPLAY");
        env.remove("QT_QPA_PLATFORM");
        p.setProcessEnvironment(env);
        p.start(FOVEA_BINARY, QStringList{"info"} + args);
        if (!p.waitForFinished(120000)) {
            p.kill();
            return {-1, {}, {}, "timed out"};
        }
        Run r{p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -2, {}, p.readAllStandardOutput(),
              p.readAllStandardError()};
        r.json = QJsonDocument::fromJson(r.out).object();
        return r;
    }

    static void checkGeometryKeys(const QJsonObject& o) {
        QCOMPARE(o["dims"].toArray().size(), 3);
        QCOMPARE(o["spacing"].toArray().size(), 3);
        QCOMPARE(o["origin"].toArray().size(), 3);
        QCOMPARE(o["direction"].toArray().size(), 9);
        QVERIFY(o["warnings"].isArray());
        QVERIFY(o["uid"].isString());
    }

  private slots:
    void initTestCase() {
        m_series = m_dir.filePath("two-series");
        m_big = smallPhantom(16);
        m_big.origin = {-5.5, 7.25, 100};
        DicomWriteOptions big;
        big.seriesUid = "1.2.826.0.1.3680043.9.9999.100";
        big.description = "big";
        writeDicomSeries(m_big, m_series.toStdString(), big);
        DicomWriteOptions small;
        small.seriesUid = "1.2.826.0.1.3680043.9.9999.200";
        small.fileNamePrefix = "small";
        small.seriesNumber = 2;
        writeDicomSeries(smallPhantom(8), (m_series + "/sub").toStdString(), small);
        QFile notes(m_series + "/notes.txt");
        QVERIFY(notes.open(QIODevice::WriteOnly));
        notes.write("not an image\n");
    }

    void describesEverySeriesAndLoadsTheLargest() {
        const Run r = info({m_series});
        QCOMPARE(r.code, 0);
        QVERIFY2(QJsonDocument::fromJson(r.out).isObject(), "stdout is one JSON object");
        const QJsonArray series = r.json["series"].toArray();
        QCOMPARE(series.size(), 2);
        for (const QJsonValue& s : series) {
            checkGeometryKeys(s.toObject());
            QCOMPARE(s["modality"].toString(), QString("CT"));
            QVERIFY(s["description"].isString());
        }
        const QJsonArray skipped = r.json["skipped"].toArray();
        QCOMPARE(skipped.size(), 1);
        QVERIFY(skipped[0]["path"].toString().endsWith("notes.txt"));
        QVERIFY(skipped[0]["reason"].toString().contains("not a DICOM file"));

        const QJsonObject loaded = r.json["loaded"].toObject();
        checkGeometryKeys(loaded);
        QCOMPARE(loaded["uid"].toString(), QString("1.2.826.0.1.3680043.9.9999.100"));
        QCOMPARE(loaded["dims"].toArray(), (QJsonArray{64, 64, 16}));
        QCOMPARE(loaded["origin"].toArray(), (QJsonArray{-5.5, 7.25, 100}));
        QCOMPARE(loaded["direction"].toArray(), (QJsonArray{1, 0, 0, 0, 1, 0, 0, 0, 1}));
        const auto [lo, hi] = std::minmax_element(m_big.data(), m_big.data() + m_big.voxelCount());
        QCOMPARE(loaded["min"].toDouble(), double(*lo));
        QCOMPARE(loaded["max"].toDouble(), double(*hi));
        double sum = 0;
        for (int64_t i = 0; i < m_big.voxelCount(); ++i)
            sum += m_big.data()[i];
        QVERIFY(std::abs(loaded["mean"].toDouble() - sum / double(m_big.voxelCount())) < 1e-9);
        QVERIFY(r.err.isEmpty());
    }

    void seriesOptionPicksTheSeries() {
        const Run r = info({m_series, "--series", "1.2.826.0.1.3680043.9.9999.200"});
        QCOMPARE(r.code, 0);
        QCOMPARE(r.json["loaded"]["uid"].toString(), QString("1.2.826.0.1.3680043.9.9999.200"));
        QCOMPARE(r.json["loaded"]["dims"].toArray(), (QJsonArray{64, 64, 8}));
    }

    void unknownSeriesIsBadInput() {
        const Run r = info({m_series, "--series", "9.9.9"});
        QCOMPARE(r.code, 2);
        QVERIFY(r.json["loaded"].isNull());
        QCOMPARE(r.json["series"].toArray().size(), 2);
        QCOMPARE(r.err.count('\n'), 1);
        QVERIFY(r.err.contains("no series with UID 9.9.9"));
    }

    void nothingLoadableIsBadInput_data() {
        QTest::addColumn<QString>("path");
        QTest::addColumn<QString>("reason");
        const QString empty = m_dir.filePath("empty");
        QDir().mkpath(empty);
        QTest::newRow("empty folder") << empty << "no DICOM image series found";
        QTest::newRow("missing path") << m_dir.filePath("nothing-here") << "no such file or folder";
        QTest::newRow("text file") << m_series + "/notes.txt" << "not a DICOM file";
    }
    void nothingLoadableIsBadInput() {
        QFETCH(QString, path);
        QFETCH(QString, reason);
        const Run r = info({path});
        QCOMPARE(r.code, 2);
        QVERIFY(r.json.contains("loaded") && r.json["loaded"].isNull());
        QCOMPARE(r.err.count('\n'), 1);
        QVERIFY2(r.err.contains(reason.toUtf8()), r.err.constData());
    }

    void metaImageFileIsOneSeries() {
        const QString path = m_dir.filePath("cube.mha");
        QFile f(path);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write("ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_SHORT\n"
                "ElementSpacing = 0.5 0.5 2\nOffset = 1 2 3\nElementDataFile = LOCAL\n");
        const int16_t voxels[8] = {-1000, 0, 40, 80, 100, 200, 300, 400};
        f.write(reinterpret_cast<const char*>(voxels), sizeof voxels);
        f.close();
        const Run r = info({path});
        QCOMPARE(r.code, 0);
        QCOMPARE(r.json["series"][0]["uid"].toString(), QString("cube.mha"));
        QCOMPARE(r.json["loaded"]["spacing"].toArray(), (QJsonArray{0.5, 0.5, 2}));
        QCOMPARE(r.json["loaded"]["min"].toDouble(), -1000.0);
        QCOMPARE(r.json["loaded"]["mean"].toDouble(), 15.0); // (-1000 + 1120) / 8
    }

    // MR (classic series and one Enhanced MR object) with 16-bit words above
    // 32767: modality MR, and min/max/mean in mapped values, unclipped.
    void mrIsReportedAsMr_data() {
        QTest::addColumn<bool>("multiFrame");
        QTest::newRow("MR Image Storage") << false;
        QTest::newRow("Enhanced MR Image Storage") << true;
    }
    void mrIsReportedAsMr() {
        QFETCH(bool, multiFrame);
        const Volume mr = mrPhantom(8);
        const QString folder = m_dir.filePath(multiFrame ? "enhanced-mr" : "classic-mr");
        DicomWriteOptions options;
        options.modality = DicomModality::MR;
        options.storage = DicomPixelStorage::Unsigned16;
        options.multiFrame = multiFrame;
        writeDicomSeries(mr, folder.toStdString(), options);
        const Run r = info({folder});
        QCOMPARE(r.code, 0);
        QCOMPARE(r.json["series"].toArray().size(), 1);
        QCOMPARE(r.json["series"][0]["modality"].toString(), QString("MR"));
        QCOMPARE(r.json["series"][0]["files"].toInt(), multiFrame ? 1 : 8);
        const QJsonObject loaded = r.json["loaded"].toObject();
        QCOMPARE(loaded["dims"].toArray(), (QJsonArray{64, 64, 8}));
        const ValueStats want = mappedStats(mr);
        QVERIFY(want.max > 32767);
        QCOMPARE(loaded["min"].toDouble(), want.min);
        QCOMPARE(loaded["max"].toDouble(), want.max);
        QVERIFY(std::abs(loaded["mean"].toDouble() - want.mean) < 1e-9 * want.mean);
        QVERIFY(loaded["warnings"].toArray().isEmpty());
    }

    void usageErrorsExitOne() {
        QCOMPARE(info({}).code, 1);
        QCOMPARE(info({"a", "b"}).code, 1);
        QCOMPARE(info({m_series, "--series"}).code, 1);
    }
};

QTEST_GUILESS_MAIN(TestInfo)
#include "tst_info.moc"
