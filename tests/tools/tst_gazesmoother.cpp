#include "GazeSmoother.h"

#include <QTest>

#include <cmath>
#include <limits>
#include <random>

using namespace fovea;

namespace {

GazeSample valid(double t, double x, double y) { return {t, x, y, true}; }
GazeSample invalid(double t) { return {t, 0.0, 0.0, false}; }

} // namespace

class TestGazeSmoother : public QObject {
    Q_OBJECT
  private slots:
    void defaultsAreThePapers() {
        const GazeSmoother::Settings s = GazeSmoother().settings();
        QCOMPARE(s.minCutoffHz, 1.0);
        QCOMPARE(s.beta, 0.007);
        QCOMPARE(s.derivativeCutoffHz, 1.0);
    }

    void filtersEachAxisLikeTheOneEuroFilter() {
        GazeSmoother smoother;
        OneEuroFilter fx, fy;
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> u(0.2, 0.8);
        for (int i = 0; i < 200; ++i) {
            const double t = i / 60.0, x = u(rng), y = u(rng);
            const GazeSample out = smoother.push(valid(t, x, y));
            QCOMPARE(out.x, fx.filter(x, t));
            QCOMPARE(out.y, fy.filter(y, t));
            QCOMPARE(out.t, t);
            QVERIFY(out.valid);
        }
    }

    void jitterAtRestIsReduced() {
        GazeSmoother smoother;
        std::mt19937 rng(11);
        std::normal_distribution<double> noise(0.0, 0.01);
        double raw = 0, out = 0;
        for (int i = 0; i < 600; ++i) {
            const double x = 0.5 + noise(rng);
            const GazeSample s = smoother.push(valid(i / 60.0, x, 0.5));
            if (i > 60) {
                raw += (x - 0.5) * (x - 0.5);
                out += (s.x - 0.5) * (s.x - 0.5);
            }
        }
        QVERIFY2(out < 0.2 * raw, qPrintable(QString("%1 vs %2").arg(out).arg(raw)));
    }

    void invalidSamplesHoldTheLastPoint() {
        GazeSmoother smoother;
        GazeSample last;
        for (int i = 0; i < 30; ++i)
            last = smoother.push(valid(i / 60.0, 0.3, 0.7));
        for (int i = 30; i < 40; ++i) {
            const GazeSample held = smoother.push(invalid(i / 60.0));
            QVERIFY(!held.valid);
            QCOMPARE(held.x, last.x);
            QCOMPARE(held.y, last.y);
            QCOMPARE(held.t, i / 60.0);
        }
        // The blink left the filter untouched: the next point goes on from the held one.
        const GazeSample after = smoother.push(valid(40 / 60.0, 0.3, 0.7));
        QVERIFY(after.valid);
        QCOMPARE(after.x, 0.3);
    }

    void invalidBeforeAnyValidIsTheCentre() {
        GazeSmoother smoother;
        const GazeSample s = smoother.push(invalid(0.0));
        QVERIFY(!s.valid);
        QCOMPARE(s.x, 0.5);
        QCOMPARE(s.y, 0.5);
    }

    void nonFiniteCoordinatesCountAsInvalid() {
        GazeSmoother smoother;
        smoother.push(valid(0.0, 0.25, 0.25));
        const double nan = std::numeric_limits<double>::quiet_NaN();
        const GazeSample s = smoother.push(valid(0.1, nan, 0.9));
        QVERIFY(!s.valid);
        QCOMPARE(s.x, 0.25);
        QCOMPARE(s.y, 0.25);
    }

    void burstsAndBackwardTimeAreGuarded() {
        GazeSmoother smoother;
        smoother.push(valid(1.0, 0.2, 0.2));
        const GazeSample same = smoother.push(valid(1.0, 0.9, 0.9)); // dt = 0
        const GazeSample back = smoother.push(valid(0.5, 0.9, 0.9)); // dt < 0
        QVERIFY(std::isfinite(same.x) && std::isfinite(back.x));
        QCOMPARE(same.x, 0.2);
        QCOMPARE(back.x, 0.2);
        QCOMPARE(back.t, 1.0); // output time never runs backwards
        const GazeSample later = smoother.push(valid(1.1, 0.9, 0.9));
        QVERIFY(later.x > 0.2 && later.x < 0.9);
        const GazeSample noTime = smoother.push(valid(std::numeric_limits<double>::quiet_NaN(), 0.9, 0.9));
        QVERIFY(std::isfinite(noTime.t) && std::isfinite(noTime.x));
    }

    void untrustedTimesAndPositionsComeOutFinite() {
        const double nan = std::numeric_limits<double>::quiet_NaN();
        const double inf = std::numeric_limits<double>::infinity();
        const double big = std::numeric_limits<double>::max();
        const double denormal = std::numeric_limits<double>::denorm_min();
        // Denormal steps first (the replay that printed nan), then every kind of bad value.
        QList<GazeSample> in;
        for (int i = 0; i < 20; ++i)
            in << valid(i * 1e-310, i % 2, 1 - i % 2);
        for (const double t : {nan, inf, -inf, denormal, 1.0, 1e308, -1e308, 1.7e308, big})
            for (const double v : {nan, inf, -inf, big, -big, 0.5, denormal})
                in << valid(t, v, 1 - v) << invalid(t) << GazeSample{t, v, v, false};
        GazeSmoother smoother;
        double lastT = -inf;
        for (qsizetype i = 0; i < in.size(); ++i) {
            const GazeSample out = smoother.push(in[i]);
            const QString where = QString("sample %1: t %2, x %3, y %4").arg(i).arg(out.t).arg(out.x).arg(out.y);
            QVERIFY2(std::isfinite(out.t) && out.t >= lastT, qPrintable(where));
            QVERIFY2(out.x >= 0.0 && out.x <= 1.0, qPrintable(where)); // false for NaN
            QVERIFY2(out.y >= 0.0 && out.y <= 1.0, qPrintable(where));
            lastT = out.t;
        }
    }

    void denormalStepsHoldThePoint() {
        GazeSmoother smoother;
        smoother.push(valid(0.0, 0.2, 0.2));
        for (int i = 1; i < 10; ++i) {
            const GazeSample s = smoother.push(valid(i * 1e-310, 0.9, 0.9));
            QCOMPARE(s.x, 0.2);
            QCOMPARE(s.y, 0.2);
        }
        // Real time passing moves it again, from the held point.
        const GazeSample later = smoother.push(valid(1 / 60.0, 0.9, 0.9));
        QVERIFY2(later.x > 0.2 && later.x < 0.9, qPrintable(QString::number(later.x)));
    }

    void positionsAreClampedToTheScreen() {
        GazeSmoother smoother;
        const GazeSample s = smoother.push(valid(0.0, 1.4, -0.2));
        QCOMPARE(s.x, 1.0);
        QCOMPARE(s.y, 0.0);
    }

    void settingsChangeTheFilter() {
        // A higher minimum cutoff follows a step faster.
        auto after = [](GazeSmoother::Settings settings) {
            GazeSmoother smoother(settings);
            GazeSample s;
            for (int i = 0; i <= 12; ++i)
                s = smoother.push(valid(i / 60.0, i < 2 ? 0.0 : 1.0, 0.5));
            return s.x;
        };
        QVERIFY(after({10.0, 0.007, 1.0}) > after({}) + 0.1);
        GazeSmoother smoother;
        smoother.setSettings({2.0, 0.1, 3.0});
        QCOMPARE(smoother.settings().minCutoffHz, 2.0);
        QCOMPARE(smoother.settings().beta, 0.1);
        QCOMPARE(smoother.settings().derivativeCutoffHz, 3.0);
    }

    void resetForgetsTheHeldPoint() {
        GazeSmoother smoother;
        smoother.push(valid(0.0, 0.1, 0.1));
        smoother.reset();
        const GazeSample s = smoother.push(invalid(0.0));
        QCOMPARE(s.x, 0.5);
        QCOMPARE(smoother.push(valid(0.0, 0.8, 0.8)).x, 0.8);
    }
};

QTEST_GUILESS_MAIN(TestGazeSmoother)
#include "tst_gazesmoother.moc"
