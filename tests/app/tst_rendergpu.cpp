// `fovea render` in gpu mode, run as a process under Xvfb: the JSON keys of
// DESIGN.md, the budget (scene key and --vram-budget), agreement with the
// cpu mode, and a clear exit 2 without a display.
#include "ImageCheck.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QTest>

#include "FoveaProcess.h"

class TestRenderGpu : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;

    using Run = fovea::test::ProcessRun;

    static Run fovea(const QStringList& args, bool withDisplay = true) {
        return fovea::test::runFovea(args, withDisplay);
    }

    QString writeScene(const char* name, const QByteArray& json) {
        return fovea::test::writeFile(QDir(m_dir.path()), name, json);
    }

    static QJsonObject json(const Run& r) { return QJsonDocument::fromJson(r.out).object(); }

  private slots:
    void gpuModeReportsTheContext() {
        const QString scene = writeScene("gpu.json", R"({"volume": "phantom:tiny", "mode": "gpu", "viewport": [200, 150]})");
        const QString out = m_dir.filePath("gpu.png");
        const Run r = fovea({"render", scene, "--out", out, "--json", "--frames", "3"});
        QVERIFY2(r.code == 0, r.err.constData());
        const QJsonObject o = json(r);
        for (const char* key : {"ms_prepare", "ms_total", "ms_context", "ms_roi", "scale_factor", "context_dims",
                                "roi_pixels", "mode"})
            QVERIFY2(o.contains(key), key);
        QCOMPARE(o["mode"].toString(), QString("gpu"));
        QCOMPARE(o["scale_factor"].toDouble(), 1.0);
        QCOMPARE(o["context_dims"].toArray(), (QJsonArray{64, 64, 64}));
        QVERIFY(o["ms_context"].toDouble() > 0);
        QVERIFY(o["ms_roi"].isNull() && o["roi_pixels"].isNull());
        QCOMPARE(QImage(out).size(), QSize(200, 150));

        // The same scene on the CPU: one optical model, so the same picture.
        const QString cpuScene = writeScene("cpu.json", R"({"volume": "phantom:tiny", "mode": "cpu", "viewport": [200, 150]})");
        const QString cpuOut = m_dir.filePath("cpu.png");
        QCOMPARE(fovea({"render", cpuScene, "--out", cpuOut}).code, 0);
        QVERIFY(fovea::test::matches(QImage(out), QImage(cpuOut), 45.0, "render-gpu-vs-cpu"));
    }

    void theBudgetShrinksTheContext() {
        const QString scene = writeScene("budget.json",
                                         R"({"volume": "phantom:tiny", "mode": "gpu", "vram_budget_mib": 0.25})");
        const Run fromScene = fovea({"render", scene, "--out", m_dir.filePath("b.png"), "--json"});
        QVERIFY2(fromScene.code == 0, fromScene.err.constData());
        const double s = json(fromScene)["scale_factor"].toDouble();
        QVERIFY2(s < 1.0 && s > 0.5, qPrintable(QString::number(s)));
        const QJsonArray dims = json(fromScene)["context_dims"].toArray();
        QVERIFY(dims[0].toInt() < 64 && dims[0].toInt() == dims[1].toInt());
        // --vram-budget overrides the scene.
        const Run overridden = fovea({"render", scene, "--out", m_dir.filePath("c.png"), "--json", "--vram-budget", "0.05"});
        QVERIFY2(overridden.code == 0, overridden.err.constData());
        QVERIFY(json(overridden)["scale_factor"].toDouble() < s);
        QCOMPARE(fovea({"render", scene, "--out", m_dir.filePath("d.png"), "--vram-budget", "-3"}).code, 1);
    }

    void hybridModeComposesTheRoiOverTheContext() {
        const QByteArray base = R"({"volume": "phantom:tiny", "viewport": [200, 150], "roi": [50, 40, 80, 60], )";
        const QString hybrid = writeScene("hybrid.json", base + R"("mode": "hybrid", "vram_budget_mib": 0.1})");
        const QString gpu = writeScene("ctx.json", base + R"("mode": "gpu", "vram_budget_mib": 0.1})");
        const QString cpu = writeScene("full.json", base + R"("mode": "cpu"})");
        const QString out = m_dir.filePath("hybrid.png"), gpuOut = m_dir.filePath("ctx.png"),
                      cpuOut = m_dir.filePath("full.png");
        const Run r = fovea({"render", hybrid, "--out", out, "--json", "--frames", "2"});
        QVERIFY2(r.code == 0, r.err.constData());
        const QJsonObject o = json(r);
        QCOMPARE(o["mode"].toString(), QString("hybrid"));
        QCOMPARE(o["roi_pixels"].toInt(), 80 * 60);
        QVERIFY(o["ms_context"].toDouble() > 0 && o["ms_roi"].toDouble() > 0);
        QVERIFY(o["scale_factor"].toDouble() < 1.0);
        QCOMPARE(fovea({"render", gpu, "--out", gpuOut}).code, 0);
        QCOMPARE(fovea({"render", cpu, "--out", cpuOut}).code, 0);
        const QImage frame(out), context(gpuOut), full(cpuOut);
        for (int y = 0; y < 150; ++y)
            for (int x = 0; x < 200; ++x) {
                const bool inRoi = x >= 50 && x < 130 && y >= 40 && y < 100;
                QCOMPARE(frame.pixel(x, y), inRoi ? full.pixel(x, y) : context.pixel(x, y));
            }
        // --overlay draws the outline: the PNG differs from the plain frame only there and inside.
        const QString overlaid = m_dir.filePath("overlay.png");
        QCOMPARE(fovea({"render", hybrid, "--out", overlaid, "--overlay"}).code, 0);
        const QImage withOverlay(overlaid);
        QCOMPARE(withOverlay.pixel(10, 10), frame.pixel(10, 10));
        QVERIFY(withOverlay.pixel(50, 70) != frame.pixel(50, 70));
    }

    void withoutADisplayItSaysSo() {
        const QString scene = writeScene("nodisplay.json", R"({"volume": "phantom:tiny", "mode": "gpu"})");
        const Run r = fovea({"render", scene, "--out", m_dir.filePath("n.png")}, false);
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("display"), r.err.constData());
    }
};

QTEST_MAIN(TestRenderGpu)
#include "tst_rendergpu.moc"
