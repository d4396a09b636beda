#include "ContextBaselines.h"
#include "ContextFilter.h"
#include "ContextVolume.h"
#include "MinMaxBlocks.h"

#include <QTest>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

using namespace fovea;

namespace {

Volume filled(Dims d, const std::function<int16_t(int64_t, int64_t, int64_t)>& value) {
    Volume v(d);
    v.spacing = {0.5, 0.5, 1.0};
    v.origin = {-10, 5, 3};
    for (int64_t k = 0; k < d.z; ++k)
        for (int64_t j = 0; j < d.y; ++j)
            for (int64_t i = 0; i < d.x; ++i)
                v.data()[v.grid().index(i, j, k)] = value(i, j, k);
    return v;
}

// Tissue-like: smooth blobs, a sharp edge and noise, so every tap matters.
Volume textured(Dims d, Vec3 spacing) {
    std::mt19937 random(7);
    std::uniform_int_distribution<int> noise(-40, 40);
    Volume v = filled(d, [&](int64_t i, int64_t j, int64_t k) {
        const double blob = 600 * std::sin(0.31 * double(i)) * std::cos(0.17 * double(j) + 0.23 * double(k));
        const double edge = i + j > d.x ? 900 : -200;
        return int16_t(blob + edge + noise(random));
    });
    v.spacing = spacing;
    return v;
}

} // namespace

Q_DECLARE_METATYPE(fovea::Vec3)

class TestContextVolume : public QObject {
    Q_OBJECT
  private slots:
    void budgetLargerThanTheVolumeKeepsItWhole() {
        const Volume v = filled({30, 20, 10}, [](int64_t, int64_t, int64_t) { return int16_t(1); });
        const ContextScale s = contextScale(v, v.byteCount() * 4, 2048);
        QCOMPARE(s.factor, 1.0);
        QCOMPARE(s.dims, v.dims());
        QCOMPARE(s.spacing, v.spacing);
    }

    void budgetShrinksEveryAxisByOneFactor() {
        const Volume v = filled({64, 40, 20}, [](int64_t, int64_t, int64_t) { return int16_t(1); });
        const ContextScale s = contextScale(v, v.byteCount() / 8, 2048);
        QVERIFY(std::abs(s.factor - 0.5) < 1e-12);
        QCOMPARE(s.dims, (Dims{32, 20, 10}));
        QVERIFY(s.bytes <= v.byteCount() / 8);
        // The same box: voxel-centre extent is kept.
        QVERIFY(std::abs(s.spacing.x * 31 - 0.5 * 63) < 1e-12);
        QVERIFY(std::abs(s.spacing.z * 9 - 1.0 * 19) < 1e-12);
    }

    void textureLimitBinds() {
        const Volume v = filled({100, 10, 10}, [](int64_t, int64_t, int64_t) { return int16_t(1); });
        const ContextScale s = contextScale(v, int64_t(1) << 30, 50);
        QCOMPARE(s.factor, 0.5);
        QCOMPARE(s.dims.x, int64_t(50));
        QCOMPARE(s.dims.y, int64_t(5));
    }

    void nonCubicAndThinVolumesStayValid() {
        const Volume v = filled({200, 3, 1}, [](int64_t, int64_t, int64_t) { return int16_t(1); });
        const ContextScale s = contextScale(v, 64, 2048); // 32 voxels
        QVERIFY(s.dims.x >= 2 && s.dims.y >= 2 && s.dims.z == 1);
        QVERIFY(s.bytes <= 64);
        QCOMPARE(contextScale(v, 8, 2048).dims, (Dims{2, 2, 1})); // the smallest grid fits exactly
        QVERIFY_THROWS_EXCEPTION(InputError, contextScale(v, 7, 2048));
        QVERIFY_THROWS_EXCEPTION(InputError, contextScale(v, 1 << 20, 1));
    }

    void constantStaysConstant() {
        const Volume v = filled({40, 36, 30}, [](int64_t, int64_t, int64_t) { return int16_t(123); });
        const ContextScale s = contextScale(v, v.byteCount() / 10, 2048);
        const Volume c = makeContextVolume(v, s);
        QCOMPARE(c.dims(), s.dims);
        QCOMPARE(c.origin, v.origin);
        for (int64_t i = 0; i < c.voxelCount(); ++i)
            QCOMPARE(c.data()[i], int16_t(123));
    }

    // A pattern at the Nyquist limit of the input: plain subsampling by 2
    // would turn it into a constant +500 (aliasing); the filter removes it.
    void highFrequenciesAreAttenuatedNotAliased() {
        const Volume v = filled({64, 16, 16}, [](int64_t i, int64_t, int64_t) { return int16_t(i % 2 ? -500 : 500); });
        const ContextScale s = contextScale(v, v.byteCount() / 8, 2048);
        const Volume c = makeContextVolume(v, s);
        double sum = 0, peak = 0;
        for (int64_t k = 2; k < c.dims().z - 2; ++k)
            for (int64_t j = 2; j < c.dims().y - 2; ++j)
                for (int64_t i = 2; i < c.dims().x - 2; ++i) {
                    sum += c.at(i, j, k);
                    peak = std::max(peak, std::abs(double(c.at(i, j, k))));
                }
        QVERIFY2(peak < 100, qPrintable(QString::number(peak)));
        QVERIFY(std::abs(sum) / double(c.voxelCount()) < 50);
    }

    // Slab by slab: the same voxels as the whole volume at once would give
    // (a linear ramp stays a ramp across slab borders), with progress.
    void slabsJoinWithoutSeamsAndReportProgress() {
        const Volume v = filled({48, 40, 120}, [](int64_t, int64_t, int64_t k) { return int16_t(10 * k); });
        const ContextScale s = contextScale(v, v.byteCount() / 8, 2048);
        std::vector<double> reports;
        const Volume c = makeContextVolume(v, s, nullptr, [&](double done) { reports.push_back(done); });
        QVERIFY(reports.size() > 2);
        QVERIFY(std::is_sorted(reports.begin(), reports.end()));
        QCOMPARE(reports.back(), 1.0);
        // Away from the ends, the context voxel at k sits at input z = k * (n-1)/(m-1).
        for (int64_t k = 3; k < c.dims().z - 3; ++k) {
            const double expected = 10.0 * double(k) * double(v.dims().z - 1) / double(c.dims().z - 1);
            QVERIFY2(std::abs(c.at(c.dims().x / 2, c.dims().y / 2, k) - expected) <= 1.0,
                     qPrintable(QStringLiteral("k %1: %2 vs %3").arg(k).arg(c.at(c.dims().x / 2, c.dims().y / 2, k)).arg(expected)));
        }
    }

    // The streamed filter is ITK's discrete Gaussian and linear resampling
    // in one pass: the voxels agree to rounding, at unit and anisotropic
    // spacings.
    void matchesItksDiscreteGaussian_data() {
        QTest::addColumn<Vec3>("spacing");
        QTest::newRow("1 mm") << Vec3{1, 1, 1};
        QTest::newRow("0.56 x 0.56 x 1.25 mm") << Vec3{0.5625, 0.5625, 1.25};
    }
    void matchesItksDiscreteGaussian() {
        QFETCH(Vec3, spacing);
        const Volume v = textured({61, 47, 53}, spacing);
        for (double share : {0.5, 0.2, 0.05}) {
            const ContextScale s = contextScale(v, int64_t(double(v.byteCount()) * share), 2048);
            const Volume ours = makeContextVolume(v, s);
            const Volume itk = bench::itkDiscreteGaussianContext(v, s);
            int worst = 0;
            for (int64_t i = 0; i < ours.voxelCount(); ++i)
                worst = std::max(worst, std::abs(int(ours.data()[i]) - int(itk.data()[i])));
            qInfo("s = %.3f (%lld x %lld x %lld): largest difference from ITK %d", s.factor, qlonglong(s.dims.x),
                  qlonglong(s.dims.y), qlonglong(s.dims.z), worst);
            QVERIFY2(worst <= 1, qPrintable(QString::number(worst)));
        }
    }

    // Each output sample's weights are a partition of unity (a constant
    // stays itself at every phase and at the faces), and an axis that keeps
    // its count is the identity.
    void axisWeightsSumToOne() {
        for (auto [n, m] : {std::pair<int64_t, int64_t>{100, 37}, {1734, 1131}, {9, 2}, {512, 51}}) {
            const ContextAxisWeights w = contextAxisWeights(n, m);
            QCOMPARE(int64_t(w.first.size()), m);
            for (int64_t o = 0; o < m; ++o) {
                const auto begin = w.weights.begin() + o * w.taps;
                QVERIFY(std::abs(std::accumulate(begin, begin + w.taps, 0.0) - 1.0) < 1e-5);
                QVERIFY(w.first[size_t(o)] >= 0 && w.first[size_t(o)] + w.taps <= n);
            }
        }
        const ContextAxisWeights same = contextAxisWeights(40, 40);
        QCOMPARE(same.taps, 1);
        for (int64_t o = 0; o < 40; ++o)
            QCOMPARE(same.first[size_t(o)], o);
    }

    // The sink sees every output slice once, in z order, and the bytes do
    // not depend on the thread count or the slab size.
    void slabsAndThreadsNeverChangeAVoxel() {
        const Volume v = textured({70, 66, 90}, {0.7, 0.7, 1.25});
        const ContextScale s = contextScale(v, v.byteCount() / 6, 2048);
        const int64_t slice = s.dims.x * s.dims.y;
        const Volume whole = makeContextVolume(v, s);
        for (int threads : {1, 2, 3})
            for (int64_t slabBytes : {int64_t(1), slice * 2 * 5, int64_t(1) << 30}) {
                std::vector<int16_t> streamed;
                int64_t next = 0;
                QVERIFY(streamContextVolume(
                    v, s,
                    [&](int64_t z0, int64_t depth, const int16_t* voxels) {
                        QCOMPARE(z0, next);
                        next += depth;
                        streamed.insert(streamed.end(), voxels, voxels + depth * slice);
                    },
                    nullptr, {}, threads, slabBytes));
                QCOMPARE(next, s.dims.z);
                QVERIFY(std::equal(streamed.begin(), streamed.end(), whole.data()));
            }
    }

    // The context's min/max blocks, accumulated from its slabs as they are
    // streamed (in any order), are those of the whole context volume.
    void blocksFromSlabsEqualBlocksOfTheWhole() {
        const Volume v = textured({45, 38, 41}, {1, 1, 1});
        const MinMaxBlocks whole(v);
        MinMaxBlocks slabs(v.dims());
        const int64_t slice = v.dims().x * v.dims().y;
        for (int64_t z0 : {int64_t(36), int64_t(0), int64_t(12), int64_t(24)}) // out of order, borders on block edges
            slabs.addSlices(z0, std::min<int64_t>(12, v.dims().z - z0), v.data() + z0 * slice);
        slabs.finish();
        QCOMPARE(slabs.blockCount(), whole.blockCount());
        for (int64_t b = 0; b < whole.blockCount(); ++b) {
            QCOMPARE(slabs.minAt(b), whole.minAt(b));
            QCOMPARE(slabs.maxAt(b), whole.maxAt(b));
        }
        QCOMPARE(slabs.storedMin(), whole.storedMin());
        QCOMPARE(slabs.storedMax(), whole.storedMax());
    }

    void cancelReturnsEmpty() {
        const Volume v = filled({40, 40, 40}, [](int64_t i, int64_t, int64_t) { return int16_t(i); });
        std::atomic<bool> cancel{true};
        QVERIFY(makeContextVolume(v, contextScale(v, v.byteCount() / 8, 2048), &cancel).isEmpty());
    }
};

QTEST_GUILESS_MAIN(TestContextVolume)
#include "tst_contextvolume.moc"
