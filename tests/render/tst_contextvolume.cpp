#include "ContextVolume.h"

#include <QTest>

#include <algorithm>
#include <cmath>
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

} // namespace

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

    void cancelReturnsEmpty() {
        const Volume v = filled({40, 40, 40}, [](int64_t i, int64_t, int64_t) { return int16_t(i); });
        std::atomic<bool> cancel{true};
        QVERIFY(makeContextVolume(v, contextScale(v, v.byteCount() / 8, 2048), &cancel).isEmpty());
    }
};

QTEST_GUILESS_MAIN(TestContextVolume)
#include "tst_contextvolume.moc"
