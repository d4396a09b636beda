// Pre-integrated classification (docs/DESIGN.md, "Pre-integrated
// classification"): the table holds the closed-form segment integral of a
// step TF at every phase, a spike between two samples is seen wherever it
// falls, a gentle ramp renders as post-classification does, and the CPU pass
// stays bitwise the same for either kernel, any thread count and with or
// without empty-space skipping.

#include "CpuRayCaster.h"
#include "Phantom.h"
#include "Preintegration.h"
#include "RayMarch.h"
#include "ReferenceRenderer.h"
#include "RenderCheck.h"

#include <QTest>

#include <cmath>
#include <vector>

using namespace fovea;
using test::Image;

namespace {

// The segment integral of a TF over a value that runs linearly from `front`
// to `back` across `ratio` opacity unit distances, by a fine midpoint rule
// in doubles: (opacity, premultiplied red).
std::pair<double, double> segmentIntegral(const TransferFunction& tf, double front, double back, double ratio) {
    constexpr int Steps = 20000;
    double transmittance = 1.0, red = 0.0;
    for (int s = 0; s < Steps; ++s) {
        const double v = front + (back - front) * (s + 0.5) / Steps;
        const double a = std::min(tf.opacityAt(v), 1.0 - 1e-12);
        const double step = -std::expm1(std::log1p(-a) * ratio / Steps);
        red += transmittance * step * tf.colorAt(v).r;
        transmittance *= 1.0 - step;
    }
    return {1.0 - transmittance, red};
}

// v(i, j, k) = slope * i: the value runs linearly along every ray parallel to x.
Volume rampAlongX(int64_t nx, int slope, double originX) {
    Volume v({nx, 4, 4});
    v.origin = {originX, 0, 0};
    for (int64_t k = 0; k < 4; ++k)
        for (int64_t j = 0; j < 4; ++j)
            for (int64_t i = 0; i < nx; ++i)
                v.data()[i + nx * (j + 4 * k)] = int16_t(slope * i);
    return v;
}

// A parallel view straight down +x through the middle of the volume.
Camera alongX(const Volume& v) {
    Camera c;
    c.parallel = true;
    c.parallelScale = 1.0;
    c.focalPoint = v.origin + Vec3{double(v.dims().x - 1) / 2, 1.5, 1.5};
    c.position = c.focalPoint - Vec3{500, 0, 0};
    c.viewUp = {0, 0, 1};
    return c;
}

// A thin shell: opaque-ish only for values 300..305 (a sixth of a step of 30).
TransferFunction spike() {
    return TransferFunction({{299, 0}, {300, 0.7}, {305, 0.7}, {306, 0}}, {{0, {1, 1, 1}}});
}

RayCastSettings preintegrated() {
    RayCastSettings s;
    s.classification = Classification::Preintegrated;
    return s;
}

} // namespace

class TestPreintegration : public QObject {
    Q_OBJECT
  private slots:
    // A step between two adjacent grid values, crossed by segments of every
    // phase, in both directions: the table holds the closed form.
    void aStepGivesTheClosedFormSegmentIntegral() {
        const TransferFunction tf({{100, 0}, {101, 0.8}}, {{100, {1, 0.2, 0.2}}, {101, {1, 0.2, 0.2}}});
        const ClassificationTable fine(tf, ValueMap{}, 0, 255);
        for (double ratio : {0.05, 0.5, 2.0}) {
            // The entries are sub-segments: 1 / RefineSteps of the step's ratio.
            const PreintegrationTable table(fine, ratio * PreintegrationTable::RefineSteps);
            QCOMPARE(table.ratio(), ratio);
            QCOMPARE(table.binWidth(), 1);
            for (int front = 90; front <= 100; front += 2)
                for (int back = 101; back <= 131; back += 3) {
                    // Closed form: depth ratio / (back - front) * (the step's
                    // exact ramp integral + -ln(0.2) per unit value above it).
                    const double ramp = (0.2 * std::log(0.2) - 0.2 + 1.0) / 0.8;
                    const double depth = ratio / double(back - front) * (ramp + -std::log(0.2) * (back - 101));
                    const double opacity = -std::expm1(-depth);
                    for (const ClassifiedSample e : {table.entry(front, back), table.entry(back, front)}) {
                        QVERIFY2(std::abs(double(e.opacity) - opacity) < 2e-6,
                                 qPrintable(QString::number(double(e.opacity) - opacity)));
                        QVERIFY(std::abs(double(e.r) - opacity) < 2e-6); // red is 1 throughout
                    }
                }
        }
    }

    // Off the grid points (a 4096-value range: several stored values per
    // bin), the bilinear read stays within the stated error of the integral.
    void lookupsBetweenGridPointsStayCloseToTheIntegral() {
        const TransferFunction tf({{-1000, 0}, {200, 0}, {260, 0.9}, {3000, 0.95}},
                                  {{-1000, {0, 0, 0}}, {200, {1, 0.3, 0.2}}, {3000, {1, 1, 1}}});
        const ClassificationTable fine(tf, ValueMap{}, -1024, 3071);
        const PreintegrationTable table(fine, 0.5 * PreintegrationTable::RefineSteps);
        QCOMPARE(table.gridPoints(), 513); // 512 bins
        QCOMPARE(table.binWidth(), 8);
        double worst = 0;
        for (double front = -300; front < 700; front += 37.3)
            for (double back = front - 400; back < front + 400; back += 29.1) {
                const auto [opacity, red] = segmentIntegral(tf, front, back, 0.5);
                const ClassifiedSample e = table.lookup(float(front), float(back));
                worst = std::max({worst, std::abs(double(e.opacity) - opacity), std::abs(double(e.r) - red)});
            }
        QVERIFY2(worst < 0.03, qPrintable(QString::number(worst)));
    }

    // A shell a sixth of a step thick: post-classification sees it only when a
    // sample lands on it; pre-integration at every phase, as the integral says.
    void aSpikeBetweenSamplesIsSeenAtEveryPhase() {
        const TransferFunction tf = spike();
        const int slope = 30; // stored units per mm: the shell is 5/30 mm thick
        const auto [opacity, red] = segmentIntegral(tf, 0, 900, 30);
        const int expected = int(std::lround(red * 255));
        int postSeen = 0;
        const Camera camera = alongX(rampAlongX(31, slope, 0)); // fixed while the volume moves
        for (int phase = 0; phase < 10; ++phase) {
            const Volume v = rampAlongX(31, slope, 0.1 * phase);
            RayCastSettings s = preintegrated();
            const Image pre = test::renderCpu(v, tf, camera, 4, 4, s);
            QVERIFY2(std::abs(pre.at(2, 2, 0) - expected) <= 3,
                     qPrintable(QString("phase %1: %2, the integral %3").arg(phase).arg(pre.at(2, 2, 0)).arg(expected)));
            s.classification = Classification::Post;
            postSeen += test::renderCpu(v, tf, camera, 4, 4, s).at(2, 2, 0) > expected / 2 ? 1 : 0;
        }
        QVERIFY(postSeen < 10); // the case this exists for: post misses the shell at some phases
    }

    // A TF gentle on the scale of a step: pre-integration renders what
    // post-classification does, within the table's error.
    void aGentleRampMatchesPostClassification() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const TransferFunction tf = TransferFunction::fromWindowLevel({400, 1200});
        const Camera c = test::phantomCamera(v, 30, 20, 1.5);
        RayCastSettings s = preintegrated();
        const Image pre = test::renderCpu(v, tf, c, 60, 40, s);
        s.classification = Classification::Post;
        const Image post = test::renderCpu(v, tf, c, 60, 40, s);
        const double db = compareImages(pre.rgba.data(), 60 * 4, post.rgba.data(), 60 * 4, {0, 0, 60, 40}).psnr;
        QVERIFY2(db > 45, qPrintable(QString::number(db)));
    }

    // The same bytes from both kernels, 1 to 8 threads, with and without
    // skipping, shaded or not, with a step factor (face segments included).
    void kernelsThreadsAndSkippingGiveTheSameBytes() {
        FOVEA_SKIP_UNLESS_SIMD();
        const Volume v = makePhantom(PhantomSize::Tiny);
        const TransferFunction tf({{150, 0}, {170, 0.9}, {1000, 1}}, {{150, {0.8, 0.3, 0.2}}, {1000, {1, 1, 0.9}}});
        for (bool shaded : {false, true})
            for (double az : {0.0, 37.0}) {
                const Camera c = test::phantomCamera(v, az, 15, 1.5);
                RayCastSettings s = preintegrated();
                s.shading.enabled = shaded;
                s.stepFactor = az > 0 ? 2 : 1;
                s.kernel = MarchKernel::Scalar;
                s.threads = 1;
                s.emptySpaceSkipping = false;
                const Image reference = test::renderCpu(v, tf, c, 53, 37, s);
                s.emptySpaceSkipping = true;
                QVERIFY(test::renderCpu(v, tf, c, 53, 37, s).rgba == reference.rgba);
                for (MarchKernel kernel : kernelsOfThisCpu())
                    for (int threads : {1, 3, 8}) {
                        s.kernel = kernel;
                        s.threads = threads;
                        RayCastStats stats;
                        QVERIFY2(test::renderCpu(v, tf, c, 53, 37, s, &stats).rgba == reference.rgba,
                                 qPrintable(QString("%1, shaded %2 az %3 threads %4")
                                                .arg(kernelName(kernel)).arg(shaded).arg(az).arg(threads)));
                        QCOMPARE(stats.kernel, kernel);
                    }
                s.raysPerPixel = 4;
                s.threads = 2;
                std::string why;
                QVERIFY2(test::everyKernelGivesTheSameBytes(v, tf, c, 53, 37, s, &why), why.c_str());
            }
    }

    // Against the reference along the same rays (integration error alone):
    // far closer on a steep, near-opaque TF (+14 dB here) and closer on a
    // gentle one (+7 dB), where refinement follows the trilinear field
    // between samples that the linear-value model cut short.
    void theReferenceAlongTheSameRaysIsCloser_data() {
        QTest::addColumn<bool>("steep");
        QTest::newRow("steep") << true;
        QTest::newRow("gentle") << false;
    }
    void theReferenceAlongTheSameRaysIsCloser() {
        QFETCH(bool, steep);
        const Volume v = makePhantom(PhantomSize::Tiny);
        const MinMaxBlocks blocks(v);
        const TransferFunction tf =
            steep ? TransferFunction({{-1000, 0}, {-600, 0}, {-500, 0.0005}, {-300, 0.0005}, {-200, 0}, {250, 0},
                                      {300, 0.01}, {3000, 0.01}},
                                     {{-500, {0.9, 0.7, 0.6}}, {250, {1, 0.95, 0.85}}, {3000, {1, 1, 1}}})
                  : TransferFunction({{-1000, 0}, {150, 0}, {250, 0.05}, {400, 0.4}, {1500, 0.8}},
                                     {{150, {0.8, 0.2, 0.15}}, {300, {0.9, 0.45, 0.3}}, {600, {1, 0.9, 0.8}}});
        const Camera c = test::phantomCamera(v, 30, 20, 1.5);
        RayCastSettings s;
        s.sampleDistance = norm(v.spacing);
        s.opacityUnitDistance = steep ? 0.001 : 1.0;
        ReferenceSettings same;
        same.raysPerPixel = 1;
        const FloatImage truth = renderReference(v, blocks, c, 90, 60, tf, s, same);
        double db[2];
        for (Classification k : {Classification::Post, Classification::Preintegrated}) {
            s.classification = k;
            const Image image = test::renderCpu(v, tf, c, 90, 60, s);
            db[int(k)] = compareToReference(image.rgba.data(), 90 * 4, truth, {0, 0, 90, 60}).psnr;
        }
        qInfo("along the same rays: post %.2f dB, pre-integrated %.2f dB", db[0], db[1]);
        QVERIFY(db[1] > db[0] + (steep ? 8 : 3));
    }

    // A step from 0 to 0.8 over stored values 100 .. 101 (bins of one value):
    // a segment is flagged exactly when its values' bins, widened by one
    // either side, reach the bin that holds the step.
    void theRefineFlagsMarkWhereTheTfChanges() {
        const TransferFunction tf({{100, 0}, {101, 0.8}}, {{100, {1, 1, 1}}});
        const ClassificationTable fine(tf, ValueMap{}, 0, 255);
        const PreintegrationTable table(fine, 1.0);
        QCOMPARE(table.binWidth(), 1);
        QVERIFY(!table.refines(90, 95));
        QVERIFY(!table.refines(95, 98)); // bins 94 .. 99 stay below the step
        QVERIFY(table.refines(95, 99));  // bin 100 holds it
        QVERIFY(table.refines(99, 95));  // either direction
        QVERIFY(table.refines(100.5f, 100.5f));
        QVERIFY(table.refines(101, 120)); // bin 100 again, after widening
        QVERIFY(!table.refines(102, 120)); // flat at 0.8 above it
        QVERIFY(table.refines(20, 200));
        const PreintegrationTable never(fine, 1.0, PreintegrationTable::DefaultBins, 0, 1.0f);
        QVERIFY(!never.refines(20, 200)); // a threshold of 1 refines nothing
    }

    // The flat runs the packet kernel tests before it gathers flags: no
    // flag for any pair of bins inside a run, each run as long as it can be
    // to the right, and on this step TF one run either side of the step.
    void flatRunsHoldNoFlag() {
        const TransferFunction tf({{100, 0}, {101, 0.8}, {180, 0.8}, {200, 0.1}}, {{100, {1, 1, 1}}});
        const ClassificationTable fine(tf, ValueMap{}, 0, 255);
        const PreintegrationTable table(fine, 1.0);
        const int bins = table.refinePoints() - 1;
        auto flag = [&](int i, int j) { return table.refineFlags()[size_t(i) * size_t(bins) + size_t(j)] != 0; };
        const auto& runs = table.flatRuns();
        QVERIFY(!runs.empty() && int(runs.size()) <= PreintegrationTable::MaxFlatRuns);
        for (const auto& [first, last] : runs) {
            QVERIFY(first <= last);
            for (int i = first; i <= last; ++i)
                for (int j = i; j <= last; ++j)
                    QVERIFY2(!flag(i, j), qPrintable(QString("run %1..%2 has a flag at %3, %4")
                                                         .arg(first).arg(last).arg(i).arg(j)));
            if (last + 1 < bins)
                QVERIFY(flag(first, last + 1));
        }
        auto runOf = [&](int bin) {
            for (size_t r = 0; r < runs.size(); ++r)
                if (runs[r][0] <= bin && bin <= runs[r][1])
                    return int(r);
            return -1;
        };
        QVERIFY(runOf(50) >= 0);
        QVERIFY(runOf(140) >= 0);
        QVERIFY(runOf(50) != runOf(140));
        QCOMPARE(runOf(100), -1); // the step's own bin refines even alone
    }

    // With nothing refined, a segment is the back half of one sample's step
    // and the front half of the next's: post-classification again, to
    // rounding, faces included.
    void withoutRefinementItIsPostClassification() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const TransferFunction tf({{150, 0}, {170, 0.9}, {1000, 1}}, {{150, {0.8, 0.3, 0.2}}, {1000, {1, 1, 0.9}}});
        for (bool shaded : {false, true}) {
            const Camera c = test::phantomCamera(v, 37, 15, 1.5);
            RayCastSettings s = preintegrated();
            s.shading.enabled = shaded;
            s.refineThreshold = 1.0f;
            const Image halves = test::renderCpu(v, tf, c, 53, 37, s);
            s.classification = Classification::Post;
            const Image post = test::renderCpu(v, tf, c, 53, 37, s);
            const double db = compareImages(halves.rgba.data(), 53 * 4, post.rgba.data(), 53 * 4, {0, 0, 53, 37}).psnr;
            QVERIFY2(db > 55, qPrintable(QString("shaded %1: %2 dB").arg(shaded).arg(db)));
        }
    }

    // The tables are kept per step ratio: a second frame builds nothing.
    void tablesAreBuiltOncePerStep() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const MinMaxBlocks blocks(v);
        const PreparedTransferFunction prepared(TransferFunction::fromWindowLevel({400, 1200}), v, blocks);
        prepared.preintegrated(0.5);
        prepared.preintegrated(0.25);
        prepared.preintegrated(0.5);
        QCOMPARE(prepared.preintegratedBuilt(), 2);
        prepared.preintegrated(0.5, PreintegrationTable::DefaultBins, 0.2f); // another threshold: another table
        QCOMPARE(prepared.preintegratedBuilt(), 3);
    }
};

QTEST_GUILESS_MAIN(TestPreintegration)
#include "tst_preintegration.moc"
