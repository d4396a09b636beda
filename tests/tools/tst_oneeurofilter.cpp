#include "OneEuroFilter.h"

#include <QTest>

#include <cmath>
#include <limits>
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

    void denormalTimeStepsAreNoTimePassed() {
        // (value - m_value) / 1e-310 overflowed to inf, then inf - inf = NaN for good.
        OneEuroFilter f;
        QCOMPARE(f.filter(0.0, 0.0), 0.0);
        for (int i = 1; i < 100; ++i) {
            const double out = f.filter(i % 2 ? 1.0 : 0.0, i * 1e-310);
            QVERIFY2(std::isfinite(out), qPrintable(QString("step %1: %2").arg(i).arg(out)));
            QCOMPARE(out, 0.0);
        }
        // Below the floor, steps add up: time is not lost, only not divided by.
        OneEuroFilter g;
        g.filter(0.0, 0.0);
        for (int i = 1; i <= 10; ++i)
            g.filter(1.0, i * 0.4e-6);
        const double after = g.filter(1.0, 4e-6 + 0.1);
        QVERIFY(after > 0.0 && after < 1.0);
        QVERIFY(std::isfinite(f.filter(1.0, 1.0)));
        QVERIFY(f.filter(1.0, 1.0) > 0.0);
    }

    void nonFiniteInputNeverComesOut() {
        const double nan = std::numeric_limits<double>::quiet_NaN();
        const double inf = std::numeric_limits<double>::infinity();
        const double big = std::numeric_limits<double>::max();
        OneEuroFilter f;
        QCOMPARE(f.filter(nan, 0.0), 0.0); // nothing to hold yet
        QCOMPARE(f.filter(0.3, nan), 0.3); // no time to start from: the raw value
        QCOMPARE(f.filter(0.3, 0.0), 0.3);
        QCOMPARE(f.filter(inf, 0.1), 0.3);
        QCOMPARE(f.filter(0.9, inf), 0.3);
        QCOMPARE(f.filter(0.9, -inf), 0.3);
        // Huge values and times overflow the arithmetic: a restart, no NaN.
        const double values[] = {big, -big, big, 0.5, -big};
        const double times[] = {1.0, 1.5, 1e308, -1e308, 1.7e308};
        for (const double v : values)
            for (const double t : times)
                QVERIFY2(std::isfinite(f.filter(v, t)), qPrintable(QString("%1 at %2").arg(v).arg(t)));
    }

    void oddParametersNeverGiveNaN() {
        const OneEuroFilter::Parameters odd[] = {{-1.0, 0.007, 1.0},
                                                 {0.0, 0.0, 0.0},
                                                 {std::numeric_limits<double>::quiet_NaN(), 1.0, 1.0},
                                                 {1.0, std::numeric_limits<double>::infinity(), -5.0}};
        for (const OneEuroFilter::Parameters& p : odd) {
            OneEuroFilter f(p);
            for (int i = 0; i < 50; ++i) {
                const double out = f.filter(i % 3 ? 0.2 : 0.8, i / 60.0);
                QVERIFY2(std::isfinite(out), qPrintable(QString("step %1: %2").arg(i).arg(out)));
            }
        }
    }
};

QTEST_GUILESS_MAIN(TestOneEuroFilter)
#include "tst_oneeurofilter.moc"
