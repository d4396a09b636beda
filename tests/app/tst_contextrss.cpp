// Issue 18's memory bound, as a process, the way `fovea render` meets a large
// study: the vhf phantom (512 x 512 x 1734, 867 MiB of voxels) in a hybrid
// frame with a 256 MiB GPU budget. The context volume (s = 0.653) is
// streamed into its texture slab by slab and has no CPU copy, so the peak
// resident set stays under the voxels + 1.1 x the context + 300 MiB (on
// llvmpipe the texture itself lives in RAM: that is the one context's worth).
// Release build only (label rss): an ASan build's shadow memory would
// measure the sanitizer.
#include <QDir>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QTest>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>

class TestContextRss : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;

    struct Outcome {
        int code = -1; // exit code, or -signal
        long peakKib = 0;
        QByteArray json;
    };

    Outcome render(const QString& scene) {
        const QString out = m_dir.filePath("out.json");
        const pid_t pid = ::fork();
        if (pid == 0) {
            if (!::freopen(out.toLocal8Bit().constData(), "w", stdout))
                ::_exit(126);
            ::freopen("/dev/null", "w", stderr);
            ::execl(FOVEA_BINARY, FOVEA_BINARY, "render", scene.toLocal8Bit().constData(), "--json", "--out",
                    m_dir.filePath("frame.png").toLocal8Bit().constData(), nullptr);
            ::_exit(127);
        }
        Outcome o;
        int status = 0;
        rusage usage{};
        ::wait4(pid, &status, 0, &usage);
        o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
        o.peakKib = usage.ru_maxrss;
        QFile f(out);
        if (f.open(QIODevice::ReadOnly))
            o.json = f.readAll();
        return o;
    }

    // `extraKeys`: more scene keys, each followed by a comma.
    QString vhfScene(const QByteArray& extraKeys) {
        const QString scene = m_dir.filePath("vhf.json");
        QFile f(scene);
        if (!f.open(QIODevice::WriteOnly))
            return {};
        f.write(R"({"volume": "phantom:vhf", "viewport": [720, 380], "mode": "hybrid", "vram_budget_mib": 256,
                   "camera": {"position": [0, 0, 1534.0], "focal_point": [0, 0, 0], "view_up": [0, 1, 0]},
                   )" + extraKeys + R"( "tf": {"window": {"level": 50, "width": 350}}, "sample_distance": 1.73})");
        return scene;
    }

  private slots:
    void initTestCase() {
        // The scratch file of a volume beyond the memory budget goes here, not into the user's cache.
        qputenv("XDG_CACHE_HOME", m_dir.filePath("cache").toLocal8Bit());
    }

    // Beyond a 256 MiB memory budget the voxels live in the volume cache:
    // whether this open builds the cache file or maps the one the last open
    // left, the peak is under the budget + 1.1 x the context + 300 MiB.
    void voxelsBeyondTheMemoryBudgetStayOnDisk() {
        const QString scene = vhfScene(R"("memory_budget_mib": 256, "roi": [252, 133, 216, 114],)");
        for (const char* use : {"built", "reused"}) {
            const Outcome o = render(scene);
            QCOMPARE(o.code, 0);
            const QJsonObject report = QJsonDocument::fromJson(o.json).object();
            QCOMPARE(report["voxels_on_disk"].toBool(), true);
            QCOMPARE(report["volume_cache"].toString(), QString(use));
            const QJsonArray dims = report["context_dims"].toArray();
            QCOMPARE(dims.size(), 3);
            const double mib = 1 << 20;
            const double context = dims[0].toDouble() * dims[1].toDouble() * dims[2].toDouble() * 2 / mib;
            const double peak = double(o.peakKib) / 1024, bound = 256 + 1.1 * context + 300;
            qInfo("on disk, %s: peak RSS %.0f MiB; budget 256 MiB, context %.0f MiB, bound %.0f MiB", use, peak,
                  context, bound);
            QVERIFY2(peak <= bound, qPrintable(QString("peak %1 MiB > %2 MiB").arg(peak).arg(bound)));
        }
        const QDir volumes(m_dir.filePath("cache/Fovea/fovea/volumes"));
        QCOMPARE(volumes.entryList({"*.fvb"}, QDir::Files).size(), 1);
    }

    void hybridVhfAt256MiBStaysNearTheVoxels() {
        const QString scene = vhfScene("");
        const Outcome o = render(scene);
        QCOMPARE(o.code, 0);
        const QJsonObject report = QJsonDocument::fromJson(o.json).object();
        const QJsonArray dims = report["context_dims"].toArray();
        QCOMPARE(dims.size(), 3);
        const double mib = 1 << 20;
        const double voxels = 512.0 * 512 * 1734 * 2 / mib;
        const double context = dims[0].toDouble() * dims[1].toDouble() * dims[2].toDouble() * 2 / mib;
        const double peak = double(o.peakKib) / 1024;
        const double bound = voxels + 1.1 * context + 300;
        qInfo("s = %.3f: peak RSS %.0f MiB; voxels %.0f MiB, context %.0f MiB, bound %.0f MiB",
              report["scale_factor"].toDouble(), peak, voxels, context, bound);
        QVERIFY(report["scale_factor"].toDouble() < 0.7);
        QVERIFY2(peak <= bound, qPrintable(QString("peak %1 MiB > %2 MiB").arg(peak).arg(bound)));
    }
};

QTEST_GUILESS_MAIN(TestContextRss)
#include "tst_contextrss.moc"
