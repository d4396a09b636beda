// The ROI governor against a simulated CPU load: frame time = fixed cost +
// k · ROI pixels, with noise, frames back to back in simulated time.
#include "RoiGovernor.h"

#include <QTest>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

using namespace fovea;

namespace {

constexpr double ViewPixels = 1920.0 * 1080.0;

struct Load {
    double fixedMs;
    double msPerMegapixel;
    double expectedMs(double fraction) const { return fixedMs + msPerMegapixel * fraction * ViewPixels * 1e-6; }
};

struct Frame {
    double t;        // simulated seconds at the frame's end
    double fraction; // the ROI it was rendered with
    double fps;      // the noise-free rate at that ROI
};

// Runs `seconds` of frames under `load`, appending to `frames`.
void simulate(RoiGovernor& governor, const Load& load, double seconds, double noise, std::mt19937& rng,
              std::vector<Frame>& frames) {
    std::normal_distribution<double> jitter(0.0, noise);
    double t = frames.empty() ? 0.0 : frames.back().t;
    const double end = t + seconds;
    while (t < end) {
        const double fraction = governor.fraction();
        const double expected = load.expectedMs(fraction);
        const double measured = std::max(0.1, expected * (1.0 + jitter(rng)));
        t += measured * 1e-3;
        frames.push_back({t, fraction, 1000.0 / expected});
        governor.addFrame(measured);
    }
}

// The frames from `from` seconds on, up to `to`.
std::vector<Frame> between(const std::vector<Frame>& frames, double from, double to) {
    std::vector<Frame> out;
    for (const Frame& f : frames)
        if (f.t >= from && f.t < to)
            out.push_back(f);
    return out;
}

double worstRateError(const std::vector<Frame>& frames, double targetFps) {
    double worst = 0;
    for (const Frame& f : frames)
        worst = std::max(worst, std::abs(f.fps / targetFps - 1.0));
    return worst;
}

// Sign changes of the ROI size's steps: a settled governor that hunts up
// and down shows them, one that holds or creeps one way does not.
int signChanges(const std::vector<Frame>& frames) {
    int changes = 0, lastSign = 0;
    for (size_t i = 1; i < frames.size(); ++i) {
        const double delta = frames[i].fraction - frames[i - 1].fraction;
        const int sign = delta > 0 ? 1 : delta < 0 ? -1 : 0;
        if (sign != 0 && lastSign != 0 && sign != lastSign)
            ++changes;
        if (sign != 0)
            lastSign = sign;
    }
    return changes;
}

RoiGovernor::Settings settings(double targetFps, double initialFraction) {
    RoiGovernor::Settings s;
    s.targetFps = targetFps;
    s.minFraction = 0.02;
    s.maxFraction = 1.0;
    s.initialFraction = initialFraction;
    return s;
}

} // namespace

class TestRoiGovernor : public QObject {
    Q_OBJECT
  private slots:
    void holdsTheFrameRateThroughLoadSteps_data() {
        QTest::addColumn<double>("targetFps");
        QTest::addColumn<double>("initialFraction");
        QTest::addColumn<double>("fixedMs");
        QTest::addColumn<double>("msPerMegapixel");
        QTest::addColumn<double>("stepFactor"); // on k at the load step
        QTest::addColumn<double>("noise");
        QTest::addColumn<int>("seed");
        // Targets reachable inside the bounds before and after the step.
        QTest::newRow("30 fps from full view, load doubles") << 30.0 << 1.0 << 8.0 << 40.0 << 2.0 << 0.03 << 1;
        QTest::newRow("30 fps from small ROI, load halves") << 30.0 << 0.02 << 8.0 << 60.0 << 0.5 << 0.03 << 2;
        QTest::newRow("60 fps, big fixed cost") << 60.0 << 0.5 << 10.0 << 20.0 << 1.5 << 0.03 << 3;
        QTest::newRow("20 fps, noisy") << 20.0 << 0.25 << 15.0 << 60.0 << 1.8 << 0.06 << 4;
        QTest::newRow("30 fps, another seed") << 30.0 << 1.0 << 8.0 << 40.0 << 2.0 << 0.03 << 5;
    }
    void holdsTheFrameRateThroughLoadSteps() {
        QFETCH(double, targetFps);
        QFETCH(double, initialFraction);
        QFETCH(double, fixedMs);
        QFETCH(double, msPerMegapixel);
        QFETCH(double, stepFactor);
        QFETCH(double, noise);
        QFETCH(int, seed);
        std::mt19937 rng{static_cast<unsigned>(seed)};
        RoiGovernor governor(settings(targetFps, initialFraction));
        std::vector<Frame> frames;
        simulate(governor, {fixedMs, msPerMegapixel}, 6.0, noise, rng, frames);
        simulate(governor, {fixedMs, msPerMegapixel * stepFactor}, 6.0, noise, rng, frames);
        const double stepAt = 6.0;
        for (const double start : {0.0, stepAt}) {
            // Within 10 % of the target from 2 s after the start or the step on.
            const std::vector<Frame> settled = between(frames, start + 2.0, start + 6.0);
            QVERIFY(!settled.empty());
            const double error = worstRateError(settled, targetFps);
            QVERIFY2(error <= 0.10, qPrintable(QString("%1 % off at %2 s").arg(100 * error).arg(start)));
            const int changes = signChanges(settled);
            QVERIFY2(changes <= 1, qPrintable(QString("%1 sign changes after %2 s").arg(changes).arg(start)));
        }
        for (const Frame& f : frames)
            QVERIFY(f.fraction >= 0.02 && f.fraction <= 1.0);
    }

    void staysInBoundsWhenTheTargetIsOutOfReach() {
        std::mt19937 rng(9);
        // Too slow even at the smallest ROI: the smallest it is.
        RoiGovernor slow(settings(60.0, 0.5));
        std::vector<Frame> frames;
        simulate(slow, {40.0, 30.0}, 5.0, 0.03, rng, frames);
        for (const Frame& f : frames)
            QVERIFY(f.fraction >= 0.02);
        QCOMPARE(slow.fraction(), 0.02);
        // Fast even with the full view: the full view it is.
        RoiGovernor fast(settings(10.0, 0.1));
        frames.clear();
        simulate(fast, {5.0, 10.0}, 5.0, 0.03, rng, frames);
        for (const Frame& f : frames)
            QVERIFY(f.fraction <= 1.0);
        QCOMPARE(fast.fraction(), 1.0);
    }

    void ignoresMeaninglessFrameTimes() {
        RoiGovernor governor(settings(30.0, 0.3));
        for (const double ms : {0.0, -5.0, std::numeric_limits<double>::quiet_NaN(),
                                std::numeric_limits<double>::infinity()})
            for (int i = 0; i < 10; ++i)
                QCOMPARE(governor.addFrame(ms), 0.3);
    }

    void oneSlowFrameMovesNothing() {
        RoiGovernor governor(settings(30.0, 0.3));
        // On target, then a single 10x spike inside a measuring window.
        for (int i = 0; i < 8; ++i)
            governor.addFrame(33.3);
        QVERIFY(governor.holding());
        const double before = governor.fraction();
        governor.addFrame(333.0);
        governor.addFrame(33.3);
        governor.addFrame(33.3);
        QCOMPARE(governor.fraction(), before);
    }

    void newTargetMeasuresAfresh() {
        RoiGovernor governor(settings(30.0, 0.3));
        governor.setTargetFps(60.0);
        QCOMPARE(governor.settings().targetFps, 60.0);
        for (int i = 0; i < 4; ++i)
            governor.addFrame(33.3); // twice too slow now
        QVERIFY(governor.fraction() < 0.3);
        governor.reset(5.0);
        QCOMPARE(governor.fraction(), 1.0); // clamped into the bounds
    }

    void roiGeometry() {
        const QSize view(1000, 500);
        QCOMPARE(roiSize(view, 1.0), view);
        QCOMPARE(roiSize(view, 0.25), QSize(500, 250));
        QCOMPARE(roiSize(view, 0.0), QSize(1, 1));
        QCOMPARE(roiAround(view, {0.5, 0.5}, {200, 100}), QRect(400, 200, 200, 100));
        // Moved inside the view at the edges, never bigger than it.
        QCOMPARE(roiAround(view, {0.0, 1.0}, {200, 100}), QRect(0, 400, 200, 100));
        QCOMPARE(roiAround(view, {0.5, 0.5}, {2000, 100}), QRect(0, 200, 1000, 100));
    }
};

QTEST_GUILESS_MAIN(TestRoiGovernor)
#include "tst_roigovernor.moc"
