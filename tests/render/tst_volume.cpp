#include "Volume.h"
#include "VolumeHistogram.h"

#include <QDir>
#include <QTemporaryDir>
#include <QTest>

#include <algorithm>

#include <numeric>

using namespace fovea;

class TestVolume : public QObject {
    Q_OBJECT
  private slots:
    void indexArithmeticPast2To31() {
        // 2048^3 = 2^33 voxels: indexed in 64 bits without allocating them.
        const VoxelGrid grid({2048, 2048, 2048});
        QCOMPARE(grid.voxelCount(), int64_t(1) << 33);
        QCOMPARE(grid.index(2047, 2047, 2047), (int64_t(1) << 33) - 1);
        QCOMPARE(grid.index(0, 0, 1024), int64_t(1) << 32);
        QCOMPARE(grid.index(5, 3, 1500), 5 + 2048 * (3 + 2048 * int64_t(1500)));
    }

    void overflowingSizesAreRefused() {
        const int64_t big = int64_t(1) << 40;
        QVERIFY_THROWS_EXCEPTION(InputError, VoxelGrid({big, big, big}));
        QVERIFY_THROWS_EXCEPTION(InputError, VoxelGrid({0, 4, 4}));
        QVERIFY_THROWS_EXCEPTION(InputError, VoxelGrid({4, -1, 4}));
    }

    void tooBigForMemoryIsRefusedUpFront() {
        try {
            Volume v({100000, 100000, 100000});
            QFAIL("a 2 PB volume was allocated");
        } catch (const InputError& e) {
            const QString message = e.what();
            QVERIFY2(message.contains("100000x100000x100000") && message.contains("PiB"),
                     qPrintable(message));
        }
    }

    // Beyond the memory budget the voxels are a mapping of a scratch file
    // that is unlinked at once: they read back as written, survive letting
    // go of their pages, and leave nothing in the folder.
    void voxelsBeyondTheBudgetGoToDisk() {
        QTemporaryDir dir;
        struct PolicyReset { // whatever the outcome, the later tests get memory-only volumes
            ~PolicyReset() { setVoxelStoragePolicy({}); }
        } reset;
        setVoxelStoragePolicy({int64_t(1) << 20, dir.path().toStdString(), {}});
        const Volume small({64, 64, 64}); // 512 KiB: within the budget
        QVERIFY(!small.onDisk());
        QVERIFY(!voxelsGoToDisk(small.voxelCount()));
        {
            Volume big({128, 128, 100}); // 3.1 MiB
            QVERIFY(big.onDisk());
            QVERIFY(voxelsGoToDisk(big.voxelCount()));
            QVERIFY(std::all_of(big.data(), big.data() + big.voxelCount(), [](int16_t v) { return v == 0; }));
            std::iota(big.data(), big.data() + big.voxelCount(), int16_t(-500));
            QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden).size(), 0);
            big.releaseResidentPages(10, 60);
            big.releaseResidentPages();
            int16_t expected = -500;
            for (int64_t i = 0; i < big.voxelCount(); ++i, ++expected)
                QCOMPARE(big.data()[i], expected);
            const Volume moved = std::move(big);
            QVERIFY(moved.onDisk());
            QCOMPARE(moved.at(5, 0, 0), int16_t(-495));
        }
        setVoxelStoragePolicy({int64_t(1) << 20, dir.filePath("missing").toStdString(), {}});
        try {
            Volume v({128, 128, 100});
            QFAIL("a volume went to a folder that does not exist");
        } catch (const InputError& e) {
            QVERIFY2(QString(e.what()).contains("missing"), e.what());
        }
        setVoxelStoragePolicy({});
        QVERIFY(!Volume({128, 128, 100}).onDisk());
        QVERIFY(defaultMemoryBudgetBytes() >= int64_t(256) << 20);
    }

    void geometry() {
        Volume v({3, 4, 5});
        v.spacing = {0.5, 1.0, 2.0};
        v.origin = {10, 20, 30};
        // i along -y, j along +x, k along +z (columns of the direction matrix).
        v.direction.m[0][0] = 0; v.direction.m[0][1] = 1;
        v.direction.m[1][0] = -1; v.direction.m[1][1] = 0;
        const Vec3 p = v.indexToWorld({2, 3, 4});
        QCOMPARE(p, (Vec3{10 + 3.0, 20 - 1.0, 30 + 8.0}));
        const Vec3 back = v.worldToIndex(p);
        QVERIFY(norm(back - Vec3{2, 3, 4}) < 1e-12);
        double b[6];
        v.bounds(b);
        QCOMPARE(b[0], 10.0);
        QCOMPARE(b[1], 13.0);
        QCOMPARE(b[2], 19.0);
        QCOMPARE(b[3], 20.0);
        QCOMPARE(v.voxelDiagonal(), std::sqrt(0.25 + 1 + 4));
    }

    void formatBytesNamesUnits() {
        QCOMPARE(QString::fromStdString(formatBytes(512)), QString("512 B"));
        QCOMPARE(QString::fromStdString(formatBytes(int64_t(3) << 30)), QString("3.0 GiB"));
    }

    // Every voxel in one bin, the bins spanning the stored range in data
    // values (the value map applied), no more bins than stored values.
    void histogramCountsEveryVoxelOnce() {
        Volume v({20, 10, 7});
        for (int64_t i = 0; i < v.voxelCount(); ++i)
            v.data()[i] = int16_t(i % 2 ? 1000 : -1000 + int(i % 100));
        v.valueMap = {1.0, -24.0};
        const VolumeHistogram h = volumeHistogram(v, 64);
        QCOMPARE(int(h.counts.size()), 64);
        QCOMPARE(std::accumulate(h.counts.begin(), h.counts.end(), int64_t(0)), v.voxelCount());
        QCOMPARE(h.minValue, -1024.0);
        QCOMPARE(h.maxValue, 1000.0 + 1 - 24.0);
        QCOMPARE(h.counts.back(), v.voxelCount() / 2); // the 1000s, all in the last bin
        Volume flat({4, 4, 4});
        std::fill_n(flat.data(), flat.voxelCount(), int16_t(7));
        const VolumeHistogram one = volumeHistogram(flat, 256);
        QCOMPARE(int(one.counts.size()), 1);
        QCOMPARE(one.counts[0], flat.voxelCount());
    }
};

QTEST_GUILESS_MAIN(TestVolume)
#include "tst_volume.moc"
