// The CPU pass's hold on a volume on disk: after each pass the least
// recently read slabs beyond the memory budget are let go, measured as the
// mapping's resident pages in /proc/self/smaps; what is let go reads back
// the same; a volume in memory is never touched.
#include "VoxelResidency.h"

#include <QTemporaryDir>
#include <QTest>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <string>

using namespace fovea;

namespace {

// Resident bytes of the mapping that starts at `p` (smaps' Rss line).
int64_t residentBytes(const void* p) {
    std::ifstream smaps("/proc/self/smaps");
    char start[32];
    std::snprintf(start, sizeof start, "%lx-", reinterpret_cast<unsigned long>(p));
    bool inside = false;
    for (std::string line; std::getline(smaps, line);) {
        if (line.find('-') != std::string::npos &&
            std::isxdigit(static_cast<unsigned char>(line[0])) && line.find(' ') > line.find('-'))
            inside = line.rfind(start, 0) == 0;
        else if (inside && line.rfind("Rss:", 0) == 0)
            return std::stoll(line.substr(4)) * 1024;
    }
    return -1;
}

constexpr int64_t SlabBytes = 64 * 64 * Volume::ReleaseSlabSlices * 2; // 256 KiB

IndexBox slices(int64_t z0, int64_t z1) {
    return {{0, 0, z0}, {63, 63, z1}};
}

// Reads a voxel of every page of slices z0..z1 (volatile: the reads are the point).
int64_t touch(const Volume& v, int64_t z0, int64_t z1) {
    int64_t sum = 0;
    const volatile int16_t* voxels = v.data();
    for (int64_t z = z0; z <= z1; ++z)
        for (int64_t i = 0; i < 64 * 64; i += 512)
            sum += voxels[z * 64 * 64 + i];
    return sum;
}

} // namespace

class TestVoxelResidency : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;

  private slots:
    void init() { setVoxelStoragePolicy({int64_t(1) << 20, m_dir.path().toStdString(), {}}); }
    void cleanup() { setVoxelStoragePolicy({}); }

    void passesAreHeldToTheBudget() {
        Volume v({64, 64, 320}); // 2.5 MiB on disk: ten slabs
        QVERIFY(v.onDisk());
        for (int64_t i = 0; i < v.voxelCount(); ++i)
            v.data()[i] = int16_t(i % 30011);
        v.releaseResidentPages();
        const int64_t expected = touch(v, 0, 319);
        v.releaseResidentPages();
        QCOMPARE(residentBytes(v.data()), int64_t(0));
        VoxelResidency residency(v, 3 * SlabBytes);
        for (int64_t s = 0; s < 10; ++s) { // a pass per slab, front to back
            residency.willRead(slices(s * 32, s * 32 + 31));
            touch(v, s * 32, s * 32 + 31);
            residency.didRead(slices(s * 32, s * 32 + 31));
            QVERIFY(residency.heldBytes() <= 3 * SlabBytes);
            QVERIFY2(residentBytes(v.data()) <= 3 * SlabBytes,
                     qPrintable(QString::number(residentBytes(v.data()))));
        }
        QCOMPARE(residentBytes(v.data()), 3 * SlabBytes); // the last three
        // One pass over all of it: held to the budget once it is done.
        touch(v, 0, 319);
        residency.didRead(slices(0, 319));
        QCOMPARE(residency.heldBytes(), 3 * SlabBytes);
        QVERIFY(residentBytes(v.data()) <= 3 * SlabBytes);
        QCOMPARE(touch(v, 0, 319), expected); // what went comes back the same
    }

    void recentSlabsStayHeld() {
        Volume v({64, 64, 320});
        VoxelResidency residency(v, 4 * SlabBytes);
        residency.didRead(slices(0, 63));    // slabs 0, 1
        residency.didRead(slices(128, 191)); // 4, 5
        touch(v, 0, 63);
        residency.didRead(slices(0, 63)); // 0, 1 again: now the newest
        touch(v, 256, 319);
        residency.didRead(slices(256, 319)); // 8, 9: 4 and 5 go
        QCOMPARE(residency.heldBytes(), 4 * SlabBytes);
        QCOMPARE(residentBytes(v.data()), 4 * SlabBytes);
    }

    void aVolumeInMemoryIsLeftAlone() {
        setVoxelStoragePolicy({});
        Volume v({64, 64, 320});
        VoxelResidency residency(v, SlabBytes);
        residency.willRead(slices(0, 319));
        residency.didRead(slices(0, 319));
        QCOMPARE(residency.heldBytes(), int64_t(0));
        residency.willRead({}); // an empty footprint: no ray meets the volume
        residency.didRead({});
    }
};

QTEST_GUILESS_MAIN(TestVoxelResidency)
#include "tst_voxelresidency.moc"
