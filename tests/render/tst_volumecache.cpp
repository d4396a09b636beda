// The persistent volume cache: a volume beyond the memory budget is built
// into a slab file once and mapped from it on the next open, voxel for
// voxel; a killed build, a truncated or a corrupted file is never reused
// (it is rebuilt and the loader is told why); another identity is another
// file; removing the cache spares the volumes open now.
#include "BrickFile.h"
#include "FileDamage.h"
#include "VolumeCache.h"

#include <QDateTime>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QTemporaryDir>
#include <QTest>
#include <atomic>
#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

using namespace fovea;

namespace {

// 61 x 47 x 70 int16: 392 KiB, three slabs of 32 slices, the last partial.
VolumeGeometry oddGeometry() {
    VolumeGeometry g;
    g.dims = {61, 47, 70};
    g.spacing = {0.7, 0.9, 1.3};
    g.origin = {-10, 4, 2};
    return g;
}

int16_t pattern(int64_t i) {
    return int16_t((i * 7919) % 4001 - 2000);
}

void fill(Volume& v) {
    for (int64_t i = 0; i < v.voxelCount(); ++i)
        v.data()[i] = pattern(i);
}

bool holdsPattern(const Volume& v) {
    for (int64_t i = 0; i < v.voxelCount(); ++i)
        if (v.data()[i] != pattern(i))
            return false;
    return true;
}

// Builds the cache of `identity` with one warning and the value map {2, -3}.
Volume build(const std::string& identity) {
    CachedVolume cached(identity, oddGeometry());
    if (cached.use() != CacheUse::Built)
        return {};
    fill(cached.volume());
    cached.volume().valueMap = {2, -3};
    return cached.finish({"a warning the loader gave"});
}

QStringList filesIn(const QString& folder) {
    return QDir(folder).entryList(QDir::Files | QDir::Hidden);
}


bool notesSay(const CachedVolume& cached, const char* words) {
    for (const std::string& n : cached.notes())
        if (QString::fromStdString(n).contains(words))
            return true;
    return false;
}

} // namespace

class TestVolumeCache : public QObject {
    Q_OBJECT

    QTemporaryDir m_dir;
    QString m_cache;

  private slots:
    void init() {
        m_cache = m_dir.filePath("volumes");
        QDir(m_cache).removeRecursively();
        QDir().mkpath(m_cache);
        // 64 KiB: the test volumes (392 KiB) go to disk.
        setVoxelStoragePolicy(
            {int64_t(64) << 10, m_dir.path().toStdString(), m_cache.toStdString()});
    }
    void cleanup() { setVoxelStoragePolicy({}); }

    void aVolumeIsBuiltOnceThenReused() {
        const Volume built = build("test:a");
        QVERIFY(built.onDisk());
        QVERIFY(holdsPattern(built));
        QCOMPARE(filesIn(m_cache).size(), 1);
        QVERIFY(filesIn(m_cache).front().endsWith(".fvb"));
        std::atomic<int64_t> checked{0}, wrongTotals{0};
        CachedVolume again("test:a", oddGeometry(), nullptr, [&](int64_t done, int64_t total) {
            wrongTotals += total != 70; // from the checking threads
            int64_t seen = checked;
            while (done > seen && !checked.compare_exchange_weak(seen, done)) {
            }
        });
        QCOMPARE(again.use(), CacheUse::Reused);
        QCOMPARE(checked.load(), int64_t(70)); // every slab checked, and told
        QCOMPARE(wrongTotals.load(), int64_t(0));
        QCOMPARE(again.notes(), std::vector<std::string>{"a warning the loader gave"});
        const Volume reused = again.finish({});
        QVERIFY(reused.onDisk());
        QVERIFY(holdsPattern(reused));
        QCOMPARE(reused.valueMap, (ValueMap{2, -3}));
        QCOMPARE(reused.spacing, oddGeometry().spacing);
        QCOMPARE(reused.origin, oddGeometry().origin);
        // Its pages go and come back from the file, unchanged.
        reused.releaseResidentPages();
        QVERIFY(holdsPattern(reused));
    }

    void underTheBudgetNothingIsCached() {
        setVoxelStoragePolicy(
            {int64_t(1) << 30, m_dir.path().toStdString(), m_cache.toStdString()});
        CachedVolume cached("test:a", oddGeometry());
        QCOMPARE(cached.use(), CacheUse::None);
        QVERIFY(!cached.volume().onDisk());
        QVERIFY(filesIn(m_cache).isEmpty());
    }

    void anotherIdentityOrGeometryIsAnotherFile() {
        build("test:a");
        CachedVolume other("test:b", oddGeometry());
        QCOMPARE(other.use(), CacheUse::Built);
        VolumeGeometry moved = oddGeometry();
        moved.origin.x += 0.5;
        CachedVolume elsewhere("test:a", moved);
        QCOMPARE(elsewhere.use(), CacheUse::Built);
    }

    // A build killed halfway (SIGKILL: no destructor runs) leaves only its
    // part file; the next open builds afresh and clears the dead part.
    void aKilledBuildIsNeverReused() {
        const pid_t child = ::fork();
        if (child == 0) {
            CachedVolume cached("test:a", oddGeometry());
            for (int64_t i = 0; i < cached.volume().voxelCount() / 2; ++i)
                cached.volume().data()[i] = pattern(i);
            ::raise(SIGKILL);
            ::_exit(0);
        }
        int status = 0;
        QCOMPARE(::waitpid(child, &status, 0), child);
        QVERIFY(WIFSIGNALED(status));
        const QStringList left = filesIn(m_cache);
        QCOMPARE(left.size(), 1);
        QVERIFY2(left.front().endsWith(QString(".%1.part").arg(child)), qPrintable(left.front()));
        CachedVolume next("test:a", oddGeometry());
        QCOMPARE(next.use(), CacheUse::Built);
        fill(next.volume());
        QVERIFY(holdsPattern(next.finish({})));
        QCOMPARE(filesIn(m_cache).size(), 1);
        QVERIFY(filesIn(m_cache).front().endsWith(".fvb"));
    }

    void aCancelledOrAbandonedBuildLeavesNothing() {
        {
            CachedVolume cached("test:a", oddGeometry());
            fill(cached.volume());
        }
        QVERIFY(filesIn(m_cache).isEmpty());
        std::atomic<bool> cancel{false};
        CachedVolume cached("test:a", oddGeometry(), &cancel);
        fill(cached.volume());
        cancel = true;
        QVERIFY_THROWS_EXCEPTION(InputError, cached.finish({}));
        QVERIFY(filesIn(m_cache).isEmpty());
    }

    void aDamagedFileIsRebuilt_data() {
        QTest::addColumn<QString>("damage");
        QTest::addColumn<QString>("reason");
        QTest::newRow("a voxel") << "voxel"
                                 << "slab 1 of the volume cache";
        QTest::newRow("truncated") << "truncate"
                                   << "truncated";
        QTest::newRow("the header") << "header"
                                    << "corrupted header";
        QTest::newRow("the notes") << "notes"
                                   << "corrupted notes";
        QTest::newRow("another file") << "junk"
                                      << "not a Fovea brick cache";
    }
    void aDamagedFileIsRebuilt() {
        QFETCH(QString, damage);
        QFETCH(QString, reason);
        build("test:a");
        const QString path = QDir(m_cache).filePath(filesIn(m_cache).front());
        const qint64 size = QFileInfo(path).size();
        if (damage == "voxel")
            test::flipByte(path, 8192 + 61 * 47 * 2 * 40); // slice 40, in the second slab
        else if (damage == "truncate")
            QVERIFY(QFile::resize(path, size - 4096));
        else if (damage == "header")
            test::flipByte(path, 30);
        else if (damage == "notes")
            test::flipByte(path, size - 3);
        else {
            QFile junk(path);
            QVERIFY(junk.open(QIODevice::WriteOnly | QIODevice::Truncate));
            junk.write(QByteArray(9000, 'x'));
        }
        CachedVolume cached("test:a", oddGeometry());
        QCOMPARE(cached.use(), CacheUse::Built);
        QVERIFY2(notesSay(cached, "discarded") && notesSay(cached, qPrintable(reason)),
                 cached.notes().empty() ? "no note" : cached.notes().front().c_str());
        fill(cached.volume());
        cached.finish({});
        QCOMPARE(CachedVolume("test:a", oddGeometry()).use(), CacheUse::Reused);
    }

    void removingTheCacheSparesOpenVolumes() {
        const Volume a = build("test:a");
        build("test:b");
        const CacheFolderUse before = volumeCacheUse();
        QCOMPARE(before.files, 2);
        QVERIFY(before.bytes > 2 * 61 * 47 * 70 * 2);
        const CacheFolderUse removed = removeCachedVolumes();
        QCOMPARE(removed.files, 2);
        QCOMPARE(removed.bytes, before.bytes);
        QCOMPARE(volumeCacheUse().files, 0);
        QVERIFY(filesIn(m_cache).isEmpty());
        a.releaseResidentPages();
        QVERIFY(holdsPattern(a));
        QCOMPARE(CachedVolume("test:a", oddGeometry()).use(), CacheUse::Built);
    }

    // Before a build the least recently used files go, until the new one
    // fits with a tenth of the disk free; a reuse counts as a use.
    void theLeastRecentlyUsedFilesMakeRoom() {
        const std::vector<CacheFile> files{{"new", 30, 3000}, {"old", 10, 1000}, {"mid", 20, 2000}};
        QCOMPARE(filesToEvict(files, 50, 120, 1000), (std::vector<std::string>{"old", "mid"}));
        QCOMPARE(filesToEvict(files, 50, 400, 1000), std::vector<std::string>{});
        QCOMPARE(filesToEvict(files, 500, 120, 1000), (std::vector<std::string>{"old", "mid", "new"}));
        build("test:a");
        const QString path = QDir(m_cache).filePath(filesIn(m_cache).front());
        {
            QFile f(path);
            QVERIFY(f.open(QIODevice::ReadWrite));
            QVERIFY(f.setFileTime(QDateTime::currentDateTime().addDays(-30), QFileDevice::FileModificationTime));
        }
        QCOMPARE(CachedVolume("test:a", oddGeometry()).use(), CacheUse::Reused);
        QVERIFY(QFileInfo(path).lastModified() > QDateTime::currentDateTime().addSecs(-60));
    }

    void aFileIdentityFollowsItsFile() {
        const QString path = m_dir.filePath("data.raw");
        QFile f(path);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write("12345");
        f.close();
        const std::string before = fileIdentity(path.toStdString());
        QCOMPARE(fileIdentity(path.toStdString()), before);
        QVERIFY(f.open(QIODevice::Append));
        f.write("6");
        f.close();
        const std::string longer = fileIdentity(path.toStdString());
        QVERIFY(longer != before);
        QVERIFY(f.open(QIODevice::ReadWrite));
        QVERIFY(f.setFileTime(QDateTime::currentDateTime().addSecs(-3600),
                              QFileDevice::FileModificationTime));
        f.close();
        QVERIFY(fileIdentity(path.toStdString()) != longer);
    }
};

QTEST_GUILESS_MAIN(TestVolumeCache)
#include "tst_volumecache.moc"
