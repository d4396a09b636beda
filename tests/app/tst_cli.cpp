// The fovea command line, run as a process: exit codes, stdout/stderr split,
// and the headless render of DESIGN.md.
#include <QImage>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QDir>
#include <QTest>

#include "FoveaProcess.h"
#include "MarchKernel.h"

using fovea::kernelName;
using fovea::kernelsOfThisCpu;

class TestCli : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;

    using Run = fovea::test::ProcessRun;

    static Run fovea(const QStringList& args, bool withDisplay = true) {
        return fovea::test::runFovea(args, withDisplay, 120000);
    }

    QString writeScene(const char* name, const QByteArray& json) {
        return fovea::test::writeFile(QDir(m_dir.path()), name, json);
    }

  private slots:
    void helpAndVersion() {
        const Run help = fovea({"--help"}, false);
        QCOMPARE(help.code, 0);
        QVERIFY(help.out.contains("render SCENE.json"));
        const Run version = fovea({"--version"}, false);
        QCOMPARE(version.code, 0);
        QVERIFY(version.out.startsWith("fovea 0."));
        QCOMPARE(fovea({"render", "--help"}, false).code, 0);
    }

    void usageErrorsExitOne_data() {
        QTest::addColumn<QStringList>("args");
        QTest::newRow("unknown option") << QStringList{"--no-such-option"};
        QTest::newRow("two paths") << QStringList{"a", "b"};
        QTest::newRow("unknown standard view") << QStringList{"--view", "sideways", "phantom:tiny"};
        QTest::newRow("slice tilt about no axis") << QStringList{"--slice-tilt", "xy:30", "phantom:tiny"};
        QTest::newRow("slice tilt past 180") << QStringList{"--slice-tilt", "lr:270", "phantom:tiny"};
        QTest::newRow("slice tilt not a number") << QStringList{"--slice-tilt", "si:nan", "phantom:tiny"};
        QTest::newRow("info without path") << QStringList{"info"};
        QTest::newRow("info unknown option") << QStringList{"info", "x", "--frobnicate"};
        QTest::newRow("render without out") << QStringList{"render", "scene.json"};
        QTest::newRow("render bad frames") << QStringList{"render", "s.json", "--out", "f.png", "--frames", "0"};
        QTest::newRow("gaze without source") << QStringList{"gaze"};
        QTest::newRow("gaze two sources") << QStringList{"gaze", "mouse", "replay:x.csv"};
        QTest::newRow("gaze zero seconds") << QStringList{"gaze", "mouse", "--seconds", "0"};
        QTest::newRow("gaze bad seconds") << QStringList{"gaze", "mouse", "--seconds", "soon"};
        QTest::newRow("gaze unknown option") << QStringList{"gaze", "mouse", "--hz", "60"};
    }
    void usageErrorsExitOne() {
        QFETCH(QStringList, args);
        const Run r = fovea(args, false);
        QCOMPARE(r.code, 1);
        QVERIFY(r.out.isEmpty());
        QVERIFY(!r.err.isEmpty());
    }

    void badInputExitsTwo() {
        const QString out = m_dir.filePath("x.png");
        QCOMPARE(fovea({"render", m_dir.filePath("missing.json"), "--out", out}, false).code, 2);
        const QString broken = writeScene("broken.json", "{\"mode\": \"cpu\", ");
        const Run r = fovea({"render", broken, "--out", out}, false);
        QCOMPARE(r.code, 2);
        QCOMPARE(r.err.count('\n'), 1); // one line says why
        const QString badPhantom = writeScene("phantom.json", R"({"mode": "cpu", "volume": "phantom:huge"})");
        QCOMPARE(fovea({"render", badPhantom, "--out", out}, false).code, 2);
        // The workstation without a display says so instead of crashing.
        QCOMPARE(fovea({"phantom:tiny"}, false).code, 2);
    }

    // Scene values that used to hang or crash the CPU pass: exit 2 at once,
    // one line naming the key, the value and the range.
    void hostileScenesExitTwoWithOneLine_data() {
        QTest::addColumn<QByteArray>("json");
        QTest::addColumn<QByteArray>("named");
        QTest::newRow("sample distance 1e-7 (billions of samples a ray)")
            << QByteArray(R"({"mode": "cpu", "volume": "phantom:tiny", "sample_distance": 1e-7})")
            << QByteArray("\"sample_distance\" is 1e-07");
        QTest::newRow("sample distance that overflows a float")
            << QByteArray(R"({"mode": "cpu", "volume": "phantom:tiny", "sample_distance": 1e39})")
            << QByteArray("\"sample_distance\" is 1e+39");
        QTest::newRow("camera 1e200 away")
            << QByteArray(R"({"mode": "cpu", "volume": "phantom:tiny", "camera": {"position": [1e200, 0, 0],
                 "focal_point": [0, 0, 0], "view_up": [0, 0, 1]}})")
            << QByteArray("\"camera.position\" is 1e+200");
    }
    void hostileScenesExitTwoWithOneLine() {
        QFETCH(QByteArray, json);
        QFETCH(QByteArray, named);
        const QString scene = writeScene("hostile.json", json);
        const Run r = fovea({"render", scene, "--out", m_dir.filePath("hostile.png")}, false);
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains(named), r.err.constData());
        QCOMPARE(r.err.count('\n'), 1);
    }

    void glModesWithoutADisplaySaySo() {
        // info has landed: a folder without series is bad input (tests/dicom/tst_info covers the rest).
        const QTemporaryDir noSeries;
        QCOMPARE(fovea({"info", noSeries.path()}, false).code, 2);
        // hybrid (the default mode) and gpu need GL, which needs a display.
        const QString hybrid = writeScene("hybrid.json", R"({"volume": "phantom:tiny"})");
        const Run r = fovea({"render", hybrid, "--out", m_dir.filePath("h.png")}, false);
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("display"), r.err.constData());
    }

    void gazeReplayPrintsJsonLines() {
        QByteArray csv = "t,x,y,valid\n";
        for (int i = 0; i < 20; ++i)
            csv += QByteArray::number(i * 0.01) + ",0.25,0.75," + (i == 10 ? "0" : "1") + "\n";
        const QString file = writeScene("walk.csv", csv);
        const Run r = fovea({"gaze", "replay:" + file, "--seconds", "1"}, false);
        QCOMPARE(r.code, 0);
        QVERIFY2(r.err.isEmpty(), r.err.constData());
        const QList<QByteArray> lines = r.out.trimmed().split('\n');
        QCOMPARE(lines.size(), 20); // the replay ends before the second is up
        double lastT = -1;
        for (qsizetype i = 0; i < lines.size(); ++i) {
            QJsonParseError error{};
            const QJsonObject o = QJsonDocument::fromJson(lines[i], &error).object();
            QCOMPARE(error.error, QJsonParseError::NoError);
            QCOMPARE(o.keys(), (QStringList{"t", "valid", "x", "y"}));
            QVERIFY(o["t"].isDouble() && o["x"].isDouble() && o["y"].isDouble() && o["valid"].isBool());
            QVERIFY(o["t"].toDouble() >= lastT && o["t"].toDouble() < 1.0);
            lastT = o["t"].toDouble();
            QCOMPARE(o["x"].toDouble(), 0.25);
            QCOMPARE(o["y"].toDouble(), 0.75);
            QCOMPARE(o["valid"].toBool(), i != 10); // the invalid row holds the point
        }
    }

    void gazeStopsAfterItsSeconds() {
        const QString file = writeScene("long.csv", "t,x,y,valid\n0,0.5,0.5,1\n60,0.5,0.5,1\n");
        const Run r = fovea({"gaze", "replay:" + file, "--seconds", "0.5"}, false);
        QCOMPARE(r.code, 0);
        QCOMPARE(r.out.count('\n'), 1);
    }

    void gazeReportsMalformedRowsAndGoesOn() {
        const QString file = writeScene("bad.csv", "t,x,y,valid\n0,0.5,0.5,1\nnot,a,row\n0.01,0.5,0.5,1\n");
        const Run r = fovea({"gaze", "replay:" + file, "--seconds", "1"}, false);
        QCOMPARE(r.code, 0);
        QCOMPARE(r.out.count('\n'), 2);
        QVERIFY2(r.err.contains("line 3"), r.err.constData());
    }

    void gazeThatCannotOpenExitsTwo_data() {
        QTest::addColumn<QStringList>("args");
        QTest::newRow("missing replay file") << QStringList{"gaze", "replay:/no/such/walk.csv", "--seconds", "1"};
        QTest::newRow("unknown scheme") << QStringList{"gaze", "tobii://localhost", "--seconds", "1"};
        QTest::newRow("bad address") << QStringList{"gaze", "opengaze://", "--seconds", "1"};
        QTest::newRow("mouse without display") << QStringList{"gaze", "mouse", "--seconds", "1"};
    }
    void gazeThatCannotOpenExitsTwo() {
        QFETCH(QStringList, args);
        const Run r = fovea(args, false);
        QCOMPARE(r.code, 2);
        QVERIFY(r.out.isEmpty());
        QCOMPARE(r.err.count('\n'), 1); // one line says why
    }

    void gazeWithNothingListeningExitsTwo() {
        // Port 1 (tcpmux) is privileged and practically never served.
        const Run r = fovea({"gaze", "opengaze://127.0.0.1:1", "--seconds", "1"}, false);
        QCOMPARE(r.code, 2);
        QVERIFY(r.out.isEmpty());
        QCOMPARE(r.err.count('\n'), 1);
        QVERIFY2(r.err.contains("cannot open"), r.err.constData());
    }

    void renderCpuHeadless() {
        const QString scene = writeScene("cpu.json", R"({"volume": "phantom:tiny", "mode": "cpu",
            "viewport": [96, 64], "colour_map": 1})");
        const QString out = m_dir.filePath("cpu.png");
        const Run r = fovea({"render", scene, "--out", out, "--json", "--frames", "3"}, false);
        QCOMPARE(r.code, 0);
        QVERIFY(r.err.contains("colour_map")); // unknown key reported on stderr
        QJsonParseError error{};
        const QJsonObject o = QJsonDocument::fromJson(r.out, &error).object();
        QCOMPARE(error.error, QJsonParseError::NoError);
        for (const char* key : {"ms_prepare", "ms_total", "ms_context", "ms_roi", "scale_factor",
                                "context_dims", "roi_pixels", "mode"})
            QVERIFY2(o.contains(key), key);
        QCOMPARE(o["mode"].toString(), QString("cpu"));
        QVERIFY(o["ms_context"].isNull() && o["scale_factor"].isNull());
        QCOMPARE(o["roi_pixels"].toInt(), 96 * 64);
        QVERIFY(o["ms_total"].toDouble() > 0);
        const QImage png(out);
        QCOMPARE(png.size(), QSize(96, 64));
        QVERIFY(!png.hasAlphaChannel());
        // The body is in the middle of the view, air at the corners.
        QVERIFY(qGray(png.pixel(48, 32)) > 40);
        QCOMPARE(png.pixel(0, 0), qRgb(0, 0, 0));
        // The kernel that ran: the fastest this CPU has, or the one FOVEA_KERNEL forces.
        QCOMPARE(o["kernel"].toString(), QString(kernelName(kernelsOfThisCpu().back())));
        qputenv("FOVEA_KERNEL", "scalar");
        const Run forced = fovea({"render", scene, "--out", m_dir.filePath("scalar.png"), "--json"}, false);
        qunsetenv("FOVEA_KERNEL");
        QCOMPARE(forced.code, 0);
        QCOMPARE(QJsonDocument::fromJson(forced.out).object()["kernel"].toString(), QString("scalar"));
        QCOMPARE(QImage(m_dir.filePath("scalar.png")), png); // every kernel, the same bytes
    }

    // A crop box that keeps only the volume's left half: the right half of
    // the body is gone (background), and --json says what cut it.
    void renderCutsTheVolume() {
        const QString scene = writeScene("crop.json", R"({"volume": "phantom:tiny", "mode": "cpu",
            "viewport": [96, 64], "crop": [0, 1000, -1000, 1000, -1000, 1000],
            "clip_planes": [{"origin": [0, 0, 0], "normal": [0, 0, 1]}]})");
        const QString out = m_dir.filePath("crop.png");
        const Run r = fovea({"render", scene, "--out", out, "--json"}, false);
        QCOMPARE(r.code, 0);
        const QJsonObject o = QJsonDocument::fromJson(r.out).object();
        QCOMPARE(o["crop"].toBool(), true);
        QCOMPARE(o["clip_planes"].toInt(), 1);
        const QImage png(out);
        const QImage whole(m_dir.filePath("cpu.png")); // renderCpuHeadless's frame of the same view
        QVERIFY(!whole.isNull());
        QVERIFY(png != whole);
        const Run bad = fovea({"render", writeScene("bad-crop.json", R"({"crop": [5, 1, 0, 1, 0, 1]})"), "--out",
                               m_dir.filePath("bad.png")}, false);
        QCOMPARE(bad.code, 2);
        QVERIFY2(bad.err.contains("\"crop\" x is 5 to 1"), bad.err.constData());
    }

    // memory_budget_mib below the volume's voxels puts them on disk, and the
    // frame is the same bytes.
    void renderWithVoxelsOnDisk() {
        qputenv("XDG_CACHE_HOME", m_dir.filePath("cache").toLocal8Bit());
        const QByteArray keys = R"("volume": "phantom:tiny", "mode": "cpu", "viewport": [96, 64])";
        const QString inMemory = writeScene("memory.json", "{" + keys + "}");
        const QString onDisk = writeScene("disk.json", "{" + keys + R"(, "memory_budget_mib": 0.25})");
        const Run a = fovea({"render", inMemory, "--out", m_dir.filePath("memory.png"), "--json"}, false);
        const Run b = fovea({"render", onDisk, "--out", m_dir.filePath("disk.png"), "--json"}, false);
        QCOMPARE(a.code, 0);
        QCOMPARE(b.code, 0);
        QCOMPARE(QJsonDocument::fromJson(a.out).object()["voxels_on_disk"].toBool(), false);
        QCOMPARE(QJsonDocument::fromJson(b.out).object()["voxels_on_disk"].toBool(), true);
        QCOMPARE(QImage(m_dir.filePath("disk.png")), QImage(m_dir.filePath("memory.png")));
        QCOMPARE(QDir(m_dir.filePath("cache/Fovea/fovea/voxels")).entryList(QDir::Files | QDir::Hidden).size(), 0);
        const QString refused = writeScene("refused.json", "{" + keys + R"(, "memory_budget_mib": 0})");
        const Run c = fovea({"render", refused, "--out", m_dir.filePath("x.png")}, false);
        QCOMPARE(c.code, 2);
        QVERIFY2(c.err.contains("memory_budget_mib"), c.err.constData());
    }
};

QTEST_GUILESS_MAIN(TestCli)
#include "tst_cli.moc"
