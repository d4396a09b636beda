#include "OneEuroFilter.h"

#include <QTest>

#include <cmath>
#include <random>

using namespace fovea;

class TestOneEuroFilter : public QObject {
    Q_OBJECT
  private slots:
    void constantInputStaysConstant() {
        OneEuroFilter f;
        for (int i = 0; i < 100; ++i)
            QCOMPARE(f.filter(0.42, i / 60.0), 0.42);
    }

    void jitterAtRestIsReduced() {
        OneEuroFilter f;
        std::mt19937 rng(7);
        std::normal_distribution<double> noise(0.0, 0.01);
        double rawVar = 0, outVar = 0;
        for (int i = 0; i < 600; ++i) {
            const double raw = 0.5 + noise(rng);
            const double out = f.filter(raw, i / 60.0);
            if (i > 60) {
                rawVar += (raw - 0.5) * (raw - 0.5);
                outVar += (out - 0.5) * (out - 0.5);
            }
        }
        QVERIFY2(outVar < 0.2 * rawVar, qPrintable(QString("%1 vs %2").arg(outVar).arg(rawVar)));
    }

    void fastMotionHasLittleLag() {
        OneEuroFilter f({1.0, 0.5, 1.0});
        double out = 0;
        for (int i = 0; i <= 30; ++i)
            out = f.filter(i < 5 ? 0.0 : 1.0, i / 60.0); // a saccade at i = 5
        QVERIFY2(out > 0.95, qPrintable(QString::number(out)));
    }

    void burstsWithoutTimeStepAreGuarded() {
        OneEuroFilter f;
        f.filter(0.2, 1.0);
        const double same = f.filter(0.9, 1.0);  // dt = 0
        const double back = f.filter(0.9, 0.5);  // dt < 0
        QVERIFY(std::isfinite(same) && std::isfinite(back));
        QCOMPARE(same, 0.2);
        QCOMPARE(back, 0.2);
        QVERIFY(std::isfinite(f.filter(0.9, 1.1)));
    }
};

QTEST_GUILESS_MAIN(TestOneEuroFilter)
#include "tst_oneeurofilter.moc"
