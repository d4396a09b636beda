// The bricked cache file of an out-of-core volume: what it holds is the
// volume, voxel for voxel; a killed, truncated or corrupted file is never
// read as a volume; its key follows the series and the geometry.
#include "BrickFile.h"
#include "FileDamage.h"
#include "CpuRayCaster.h"
#include "Phantom.h"
#include "RayFootprint.h"
#include "RenderCheck.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QTemporaryDir>
#include <QTest>
#include <atomic>
#include <vector>

using namespace fovea;

namespace {

// An odd-sized volume, so that edge bricks are partial on every axis.
Volume oddVolume() {
    Volume v({45, 37, 70});
    for (int64_t i = 0; i < v.voxelCount(); ++i)
        v.data()[i] = int16_t((i * 7919) % 4001 - 2000);
    v.spacing = {0.7, 0.9, 1.3};
    v.origin = {-10, 4, 2};
    v.valueMap = {1, -1024};
    return v;
}

std::vector<int16_t> boxOf(const Volume& v, const IndexBox& box) {
    std::vector<int16_t> out;
    for (int64_t z = box.lo[2]; z <= box.hi[2]; ++z)
        for (int64_t y = box.lo[1]; y <= box.hi[1]; ++y)
            for (int64_t x = box.lo[0]; x <= box.hi[0]; ++x)
                out.push_back(v.at(x, y, z));
    return out;
}

std::vector<int16_t> readBox(const BrickFile& file, const IndexBox& box) {
    std::vector<int16_t> out(size_t(box.voxelCount()));
    file.read(box, out.data());
    return out;
}


} // namespace

class TestBrickFile : public QObject {
    Q_OBJECT
  private slots:
    void holdsTheVolumeVoxelForVoxel() {
        QTemporaryDir dir;
        const Volume v = oddVolume();
        const QString path = dir.filePath("odd.fvb"), key = brickCacheKey("test:odd", v.geometry());
        QVERIFY(writeBrickFile(path, v, key));
        QVERIFY(!QFile::exists(path + ".part"));
        const auto file = BrickFile::open(path, key);
        QCOMPARE(file->geometry().dims, v.dims());
        QCOMPARE(file->geometry().spacing, v.spacing);
        QCOMPARE(file->geometry().origin, v.origin);
        QCOMPARE(file->geometry().valueMap, v.valueMap);
        QCOMPARE(file->brickCount(), int64_t(2 * 2 * 3));
        const IndexBox whole = IndexBox::whole(v.dims());
        QVERIFY(readBox(*file, whole) == boxOf(v, whole));
        for (const IndexBox& box :
             {IndexBox{{0, 0, 0}, {0, 0, 0}}, IndexBox{{31, 30, 31}, {33, 33, 64}},
              IndexBox{{5, 36, 60}, {44, 36, 69}}})
            QVERIFY(readBox(*file, box) == boxOf(v, box));
        std::vector<int16_t> scratch(8);
        QVERIFY_THROWS_EXCEPTION(InputError, file->read({{40, 0, 0}, {45, 1, 0}}, scratch.data()));
    }

    // What the out-of-core path renders: the ROI from the footprint read
    // out of the brick file equals the in-memory ROI, byte for byte.
    void anRoiFromTheBrickFileIsTheInMemoryRoi() {
        QTemporaryDir dir;
        const Volume v = makePhantom(PhantomSize::Tiny);
        const QString path = dir.filePath("tiny.fvb");
        QVERIFY(writeBrickFile(path, v, brickCacheKey("phantom:tiny", v.geometry())));
        const auto file = BrickFile::open(path);
        const MinMaxBlocks blocks(v);
        const PreparedTransferFunction tf(TransferFunction::fromWindowLevel({50, 350}), v, blocks);
        const Camera c = test::phantomCamera(v, 40, 15, 1.5);
        const int w = 60, h = 40;
        const PixelRect roi{18, 9, 12, 10};
        RayCastSettings s;
        s.shading.enabled = true;
        s.raysPerPixel = 4;
        std::vector<uint8_t> memory(size_t(w * h * 4), 0), fromFile(size_t(w * h * 4), 0);
        CpuRayCaster(v, blocks).render(c, w, h, roi, tf, s, memory.data(), w * 4);
        const IndexBox box = rayFootprint(c, w, h, roi, file->geometry());
        QVERIFY(box.voxelCount() < v.voxelCount());
        const std::vector<int16_t> window = readBox(*file, box);
        CpuRayCaster(file->geometry(), {window.data(), box}, blocks)
            .render(c, w, h, roi, tf, s, fromFile.data(), w * 4);
        QVERIFY(memory == fromFile);
    }

    // A conversion stopped, or a writer that dies unfinished, leaves no file
    // under the cache's name and no part file.
    void aStoppedConversionLeavesNothing() {
        QTemporaryDir dir;
        const Volume v = oddVolume();
        const QString path = dir.filePath("odd.fvb");
        std::atomic<bool> cancel{true};
        QVERIFY(!writeBrickFile(path, v, "k", &cancel));
        QVERIFY(!QFile::exists(path));
        QVERIFY(!QFile::exists(path + ".part"));
        {
            BrickFileWriter writer(path, v.geometry(), "k");
            writer.addSlices(0, 40, v.data());
            QVERIFY(QFile::exists(path + ".part"));
            QVERIFY(!QFile::exists(path));
            QVERIFY_THROWS_EXCEPTION(InputError, writer.finish()); // slices 40..69 missing
        }
        QVERIFY(!QFile::exists(path));
        QVERIFY(!QFile::exists(path + ".part"));
        QVERIFY_THROWS_EXCEPTION(InputError, BrickFile::open(path));
    }

    void aDamagedFileIsRefused() {
        QTemporaryDir dir;
        const Volume v = oddVolume();
        const QString path = dir.filePath("odd.fvb");
        auto fresh = [&] {
            QFile::remove(path);
            QVERIFY(writeBrickFile(path, v, "key"));
        };
        auto refusedWith = [&](const char* words) {
            try {
                const auto file = BrickFile::open(path, "key");
                std::vector<int16_t> all(size_t(v.voxelCount()));
                file->read(IndexBox::whole(v.dims()), all.data());
            } catch (const InputError& e) {
                return QString(e.what()).contains(words);
            }
            return false;
        };
        fresh();
        const qint64 size = QFileInfo(path).size();
        QVERIFY(QFile::resize(path, size - 100));
        QVERIFY(refusedWith("truncated"));
        fresh();
        test::flipByte(path, size - 5000); // inside the last brick
        QVERIFY(refusedWith("is corrupted"));
        fresh();
        test::flipByte(path, 20); // the header's dimensions
        QVERIFY(refusedWith("corrupted header"));
        fresh();
        test::flipByte(path, 4096 + 2); // the checksum table
        QVERIFY(refusedWith("corrupted checksum table"));
        fresh();
        QVERIFY(!refusedWith("")); // an undamaged file reads
        QFile junk(dir.filePath("junk.fvb"));
        QVERIFY(junk.open(QIODevice::WriteOnly));
        junk.write(QByteArray(8192, 'x'));
        junk.close();
        QVERIFY_THROWS_EXCEPTION(InputError, BrickFile::open(junk.fileName()));
    }

    void theKeyFollowsTheSeriesAndTheGeometry() {
        const Volume v = oddVolume();
        const VolumeGeometry g = v.geometry();
        const QString key = brickCacheKey("series:1.2.3", g);
        QCOMPARE(brickCacheKey("series:1.2.3", g), key);
        QVERIFY(brickCacheKey("series:1.2.4", g) != key);
        VolumeGeometry moved = g;
        moved.origin.z += 0.5;
        QVERIFY(brickCacheKey("series:1.2.3", moved) != key);
        VolumeGeometry resized = g;
        resized.dims.z += 1;
        QVERIFY(brickCacheKey("series:1.2.3", resized) != key);
        VolumeGeometry rescaled = g;
        rescaled.valueMap.scale = 2;
        QVERIFY(brickCacheKey("series:1.2.3", rescaled) != key);
        QTemporaryDir dir;
        const QString path = dir.filePath("odd.fvb");
        QVERIFY(writeBrickFile(path, v, key));
        QVERIFY_THROWS_EXCEPTION(InputError,
                                 BrickFile::open(path, brickCacheKey("series:1.2.4", g)));
        QCOMPARE(BrickFile::open(path, key)->key(), key);
    }
};

QTEST_APPLESS_MAIN(TestBrickFile)
#include "tst_brickfile.moc"
