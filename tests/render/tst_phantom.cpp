#include "Phantom.h"

#include <QCryptographicHash>
#include <QDir>
#include <QTemporaryDir>
#include <QTest>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>

using namespace fovea;
namespace hu = fovea::phantom_hu;

class TestPhantom : public QObject {
    Q_OBJECT

    static QByteArray checksum(const Volume& v) {
        return QCryptographicHash::hash(
            QByteArrayView(reinterpret_cast<const char*>(v.data()), qsizetype(v.byteCount())),
            QCryptographicHash::Sha256);
    }

    static Vec3 extentOf(PhantomSize size) {
        const PhantomSpec s = phantomSpec(size);
        return {double(s.dims.x - 1) * s.spacing.x, double(s.dims.y - 1) * s.spacing.y,
                double(s.dims.z - 1) * s.spacing.z};
    }

  private slots:
    void namedSizes() {
        QCOMPARE(phantomSpec(PhantomSize::Tiny).dims, (Dims{64, 64, 64}));
        const PhantomSpec cenovix = phantomSpec(PhantomSize::Cenovix);
        QCOMPARE(cenovix.dims, (Dims{512, 512, 361}));
        QCOMPARE(std::round(norm(cenovix.spacing) * 1000) / 1000, 0.974);
        const PhantomSpec vhf = phantomSpec(PhantomSize::Vhf);
        QCOMPARE(vhf.dims, (Dims{512, 512, 1734}));
        QCOMPARE(vhf.dims.x * vhf.dims.y * vhf.dims.z, int64_t(454557696));
        QCOMPARE(phantomSizeFromName("vhf"), std::optional(PhantomSize::Vhf));
        QCOMPARE(phantomSizeFromName("giant"), std::optional(PhantomSize::Giant));
        QCOMPARE(phantomName(PhantomSize::Giant), std::string("giant"));
        QVERIFY(!phantomSizeFromName("huge"));
    }

    void deterministic() {
        const Volume a = makePhantom(PhantomSize::Tiny);
        const Volume b = makePhantom(PhantomSize::Tiny);
        QCOMPARE(a.dims(), (Dims{64, 64, 64}));
        QCOMPARE(checksum(a), checksum(b));
        // Centred on the patient-space origin, identity orientation, HU.
        double bounds[6];
        a.bounds(bounds);
        QVERIFY(std::abs(bounds[0] + bounds[1]) < 1e-9);
        QVERIFY(std::abs(bounds[4] + bounds[5]) < 1e-9);
        QCOMPARE(a.valueMap, (ValueMap{1.0, 0.0}));
    }

    // Every structure of DESIGN.md is where the anatomy puts it, with its HU.
    void structuresAtKnownPoints() {
        const Vec3 e = extentOf(PhantomSize::Cenovix);
        const double bodyA = 0.45 * e.x, bodyB = 0.35 * e.y;
        QCOMPARE(phantomTissueAt({0.49 * e.x, 0, 0}, e), hu::Air);
        QCOMPARE(phantomTissueAt({0, -bodyB + 4, 0}, e), hu::Fat);
        QCOMPARE(phantomTissueAt({0, -0.5 * bodyB, -0.4 * e.z}, e), hu::SoftTissue);
        // Lungs in the upper (superior) half, not in the lower.
        QCOMPARE(phantomTissueAt({0.47 * bodyA, -0.05 * bodyB, 0.25 * e.z}, e), hu::Lung);
        QCOMPARE(phantomTissueAt({0.47 * bodyA, -0.05 * bodyB, -0.25 * e.z}, e), hu::SoftTissue);
        // Spine: trabecular core, cortical shell, posterior (+y in LPS).
        const double spineY = 0.62 * bodyB;
        QCOMPARE(phantomTissueAt({0, spineY, 10}, e), hu::Trabecular);
        QCOMPARE(phantomTissueAt({16.5, spineY, 10}, e), hu::Cortical);
        // Aorta with contrast, anterior of the spine.
        QCOMPARE(phantomTissueAt({4.5, spineY - 18 - 12 - 6, 0}, e), hu::Contrast);
        // Kidneys: cortex around medulla, in the lower half.
        const Vec3 kidney{0.48 * bodyA, 0.45 * bodyB, -0.25 * e.z};
        QCOMPARE(phantomTissueAt(kidney + Vec3{0, 0, 10}, e), hu::KidneyMedulla);
        QCOMPARE(phantomTissueAt(kidney + Vec3{25, 0, 10}, e), hu::KidneyCortex);
        // Renal artery, 3 mm wide: contrast on its axis, not 2 mm off it.
        const Vec3 aorta{4.5, spineY - 36, kidney.z};
        const Vec3 mid = 0.5 * (aorta + kidney);
        QCOMPARE(phantomTissueAt(mid, e), hu::Contrast);
        QCOMPARE(phantomTissueAt(mid + Vec3{0, 0, 1.2}, e), hu::Contrast);
        QVERIFY(phantomTissueAt(mid + Vec3{0, 0, 2.0}, e) != hu::Contrast);
        // Ribs: bone 3 mm thick just inside the fat rim, in the thorax bands.
        bool sawRib = false;
        int ribSamples = 0;
        for (double y = -bodyB; y < -bodyB + 20; y += 0.05) {
            if (phantomTissueAt({0.3 * bodyA, y * 0.92, 0.25 * e.z + 2.0}, e) == hu::Rib) {
                sawRib = true;
                ++ribSamples;
            }
        }
        QVERIFY(sawRib);
        QVERIFY2(ribSamples * 0.05 >= 1.5 && ribSamples * 0.05 <= 5.0, "rib 2-4 mm thick");
    }

    // The voxels are the tissue classes plus noise of sigma ~12 HU, and the
    // body fills ~90 % x 70 % of the field of view.
    void voxelsAreTissuePlusNoise() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const Vec3 e = extentOf(PhantomSize::Tiny);
        std::map<int, int64_t> classCount;
        double sum = 0, sumSq = 0;
        int64_t n = 0, bodyCentreRow = 0;
        const Dims d = v.dims();
        for (int64_t k = 0; k < d.z; ++k)
            for (int64_t j = 0; j < d.y; ++j)
                for (int64_t i = 0; i < d.x; ++i) {
                    const int tissue = phantomTissueAt(v.indexToWorld({double(i), double(j), double(k)}), e);
                    const double noise = v.at(i, j, k) - tissue;
                    sum += noise;
                    sumSq += noise * noise;
                    ++n;
                    ++classCount[tissue];
                    if (k == d.z / 4 && j == d.y / 2 && tissue != hu::Air)
                        ++bodyCentreRow;
                }
        const double mean = sum / double(n);
        const double sigma = std::sqrt(sumSq / double(n) - mean * mean);
        QVERIFY2(std::abs(mean) < 0.2, qPrintable(QString::number(mean)));
        QVERIFY2(std::abs(sigma - hu::NoiseSigma) < 0.5, qPrintable(QString::number(sigma)));
        for (int tissue : {hu::Air, hu::Lung, hu::Fat, hu::SoftTissue, hu::KidneyCortex,
                           hu::KidneyMedulla, hu::Trabecular, hu::Cortical, hu::Contrast})
            QVERIFY2(classCount[tissue] > 0, qPrintable(QString("HU %1 missing").arg(tissue)));
        // 90 % of the width along the centre row (within a voxel either side).
        QVERIFY2(std::abs(double(bodyCentreRow) / double(d.x) - 0.9) < 2.5 / double(d.x),
                 qPrintable(QString::number(bodyCentreRow)));
    }

    void cancelReturnsEmpty() {
        std::atomic<bool> cancel{true};
        QVERIFY(makePhantom(PhantomSize::Tiny, &cancel).isEmpty());
    }

    // Beyond the memory budget the phantom is generated straight into the
    // volume cache (the giant one, 32 GiB, never exists in memory), with
    // progress, and the next one is mapped from it; a cancelled one leaves
    // no file.
    void beyondTheBudgetThePhantomGoesToTheVolumeCache() {
        const PhantomSpec giant = phantomSpec(PhantomSize::Giant);
        QCOMPARE(giant.dims.x * giant.dims.y * giant.dims.z * 2, int64_t(32) << 30);
        const Volume inMemory = makePhantom(PhantomSize::Tiny);
        QTemporaryDir dir;
        struct PolicyReset {
            ~PolicyReset() { setVoxelStoragePolicy({}); }
        } reset;
        setVoxelStoragePolicy({int64_t(64) << 10, dir.path().toStdString(), dir.path().toStdString()});
        std::atomic<bool> cancel{true};
        QVERIFY(makePhantom(PhantomSize::Tiny, &cancel).isEmpty());
        QVERIFY(QDir(dir.path()).entryList(QDir::Files).isEmpty());
        int64_t lastDone = 0;
        CacheUse use = CacheUse::None;
        const Volume built = makePhantom(PhantomSize::Tiny, nullptr, &use, [&](int64_t done, int64_t total) {
            if (total == inMemory.dims().z)
                lastDone = std::max(lastDone, done);
        });
        QCOMPARE(use, CacheUse::Built);
        QCOMPARE(lastDone, inMemory.dims().z);
        QVERIFY(built.onDisk());
        QVERIFY(std::equal(built.data(), built.data() + built.voxelCount(), inMemory.data()));
        const Volume reused = makePhantom(PhantomSize::Tiny, nullptr, &use);
        QCOMPARE(use, CacheUse::Reused);
        QVERIFY(std::equal(reused.data(), reused.data() + reused.voxelCount(), inMemory.data()));
        QCOMPARE(reused.origin, inMemory.origin);
        QCOMPARE(reused.spacing, inMemory.spacing);
    }
};

QTEST_GUILESS_MAIN(TestPhantom)
#include "tst_phantom.moc"
