#include "CpuRayCaster.h"
#include "Phantom.h"
#include "RayJitter.h"
#include "ReferenceRenderer.h"
#include "RenderCheck.h"

#include <QTest>

#include <cmath>
#include <stdexcept>
#include <vector>

using namespace fovea;

namespace {

using test::Image;
using test::phantomCamera;

Volume constantVolume(Dims dims, int16_t value) {
    Volume v(dims);
    std::fill(v.data(), v.data() + v.voxelCount(), value);
    return v;
}

TransferFunction constantTf(double opacity) {
    return TransferFunction({{0, opacity}}, {{0, {1, 1, 1}}});
}

Image render(const Volume& volume, const TransferFunction& tf, const Camera& camera, int w, int h,
             const RayCastSettings& settings, RayCastStats* stats = nullptr) {
    return test::renderCpu(volume, tf, camera, w, h, settings, stats);
}

// A parallel camera looking down -z at the centre of a slab [0, 1]^2 x [0, L],
// its plane half a step above the slab so that exactly L / dt samples fall in.
// `phase` moves the plane so the faces fall elsewhere between two samples.
Camera slabCamera(double length, double dt, double phase = 0.5) {
    Camera c;
    c.parallel = true;
    c.parallelScale = 0.25;
    c.position = {0.5, 0.5, length + 10 * dt + phase * dt};
    c.focalPoint = {0.5, 0.5, 0};
    return c;
}


} // namespace

class TestCpuRayCaster : public QObject {
    Q_OBJECT
  private slots:
    // 1 - exp(-sigma L) for a homogeneous slab, at every step size.
    void homogeneousSlabMatchesClosedForm() {
        const Volume slab = constantVolume({2, 2, 11}, 100); // L = 10 mm
        const double a = 0.1, sigma = -std::log(1 - a);
        const double expected = 255.0 * (1 - std::exp(-sigma * 10.0));
        for (double dt : {0.125, 0.25, 0.5, 1.0, 2.0, 5.0}) {
            RayCastSettings s;
            s.sampleDistance = dt;
            const Image img = render(slab, constantTf(a), slabCamera(10, dt), 4, 4, s);
            for (int y = 0; y < 4; ++y)
                for (int x = 0; x < 4; ++x)
                    QVERIFY2(std::abs(img.at(x, y, 0) - expected) <= 0.5 + 1e-3,
                             qPrintable(QString("dt %1: %2 vs %3").arg(dt).arg(img.at(x, y, 0)).arg(expected)));
        }
    }

    // Wherever the faces fall between samples, the first and last samples
    // stand for the ray up to the faces, so the slab keeps its thickness:
    // whole steps for them would be off by up to a step (here up to 1/5 of
    // the optical depth at dt = 2).
    void slabFacesBetweenSamplesKeepTheClosedForm() {
        const Volume slab = constantVolume({2, 2, 11}, 100); // L = 10 mm
        const double a = 0.1, sigma = -std::log(1 - a);
        const double expected = 255.0 * (1 - std::exp(-sigma * 10.0));
        for (double dt : {0.5, 2.0, 3.0}) {
            for (double phase : {0.0, 0.1, 0.3, 0.7, 0.95}) {
                RayCastSettings s;
                s.sampleDistance = dt;
                for (MarchKernel kernel : kernelsOfThisCpu()) {
                    s.kernel = kernel;
                    const Image img = render(slab, constantTf(a), slabCamera(10, dt, phase), 8, 4, s);
                    QVERIFY2(std::abs(img.at(3, 2, 0) - expected) <= 0.5 + 1e-3,
                             qPrintable(QString("dt %1 phase %2: %3 vs %4")
                                            .arg(dt).arg(phase).arg(img.at(3, 2, 0)).arg(expected)));
                }
            }
        }
    }

    // Jittered rays start anywhere within a step, and the face samples still
    // hold the slab to its thickness: every pixel of a homogeneous slab
    // keeps the closed form, in every kernel.
    void jitteredRaysKeepTheSlabsClosedForm() {
        const Volume slab = constantVolume({2, 2, 11}, 100); // L = 10 mm
        const double a = 0.1, sigma = -std::log(1 - a);
        const double expected = 255.0 * (1 - std::exp(-sigma * 10.0));
        for (double dt : {0.5, 2.0, 3.0}) {
            RayCastSettings s;
            s.sampleDistance = dt;
            s.rayJitter = true;
            for (MarchKernel kernel : kernelsOfThisCpu()) {
                s.kernel = kernel;
                const Image img = render(slab, constantTf(a), slabCamera(10, dt), 8, 8, s); // all inside the slab
                for (int y = 0; y < 8; ++y)
                    for (int x = 0; x < 8; ++x)
                        QVERIFY2(std::abs(img.at(x, y, 0) - expected) <= 0.5 + 1e-3,
                                 qPrintable(QString("dt %1 pixel %2,%3: %4 vs %5")
                                                .arg(dt).arg(x).arg(y).arg(img.at(x, y, 0)).arg(expected)));
            }
        }
    }

    // The hash is pinned (GLSL computes the same integers), spreads its
    // starts evenly over the step, and neighbours do not share a start.
    void rayStartJitterIsPinnedAndEven() {
        QCOMPARE(jitterHash(0), 0u);
        QCOMPARE(jitterHash(1), 0x688990c0u); // lowbias32(1)
        static_assert(rayStartJitter(0, 0) == 0.0);
        double sum = 0;
        int histogram[8] = {};
        int sameAsLeft = 0;
        for (uint32_t y = 0; y < 256; ++y)
            for (uint32_t x = 0; x < 256; ++x) {
                const double j = rayStartJitter(x, y);
                QVERIFY(j >= 0.0 && j < 1.0);
                QCOMPARE(double(float(j)), j); // 24 bits: exact in a float, as the shader has it
                sum += j;
                ++histogram[int(j * 8)];
                sameAsLeft += x > 0 && std::abs(j - rayStartJitter(x - 1, y)) < 1.0 / 64;
            }
        QVERIFY2(std::abs(sum / 65536.0 - 0.5) < 0.005, qPrintable(QString::number(sum / 65536.0)));
        for (int bin : histogram)
            QVERIFY2(std::abs(bin - 8192) < 400, qPrintable(QString::number(bin)));
        QVERIFY2(sameAsLeft < 65536 / 64 * 2, qPrintable(QString::number(sameAsLeft)));
    }

    // Jittered or not, a pixel does not depend on the kernel, the thread
    // count or the rectangle it was cast in; jitter moves the samples of
    // every ray (the picture changes) and the same way every time.
    void jitterKeepsEveryKernelAlikeAndIsDeterministic() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const MinMaxBlocks blocks(v);
        const TransferFunction bone({{150, 0}, {400, 0.6}, {1000, 0.9}}, {{150, {0.8, 0.3, 0.2}}, {1000, {1, 1, 0.9}}});
        for (int rpp : {1, 4}) {
            RayCastSettings s;
            s.sampleDistance = 1.3;
            s.raysPerPixel = rpp;
            const Camera c = phantomCamera(v, 33, 25, 1.5);
            const Image plain = render(v, bone, c, 61, 40, s);
            s.rayJitter = true;
            const Image jittered = render(v, bone, c, 61, 40, s);
            QVERIFY(plain.rgba != jittered.rgba);
            QVERIFY(render(v, bone, c, 61, 40, s).rgba == jittered.rgba);
            for (int threads : {1, 3}) {
                s.threads = threads;
                QVERIFY(render(v, bone, c, 61, 40, s).rgba == jittered.rgba);
            }
            const PreparedTransferFunction tf(bone, v, blocks);
            std::vector<uint8_t> part(size_t(61 * 40 * 4), 0);
            const PixelRect roi{13, 7, 29, 21};
            CpuRayCaster(v, blocks).render(c, 61, 40, roi, tf, s, part.data(), 61 * 4);
            for (int y = roi.y; y < roi.y + roi.height; ++y)
                for (int x = roi.x; x < roi.x + roi.width; ++x)
                    QCOMPARE(part[size_t((y * 61 + x) * 4)], jittered.rgba[size_t((y * 61 + x) * 4)]);
            if (cpuHasKernel(MarchKernel::Avx2)) {
                std::string why;
                QVERIFY2(test::everyKernelGivesTheSameBytes(v, bone, c, 61, 40, s, &why), why.c_str());
            }
        }
    }

    // Only the slice on the top face is dense, so the field falls linearly to
    // 0 one voxel inside: optical depth 1 + (1 - c) ln(1 - c) / c for a TF
    // ramping to opacity c per unit. Without the face sample, rays whose first
    // t_k fell more than a voxel inside missed the slice altogether.
    void aDenseSliceOnAFaceShowsAtEveryPhase() {
        Volume v = constantVolume({2, 2, 11}, 0);
        for (int64_t i = 0; i < 4; ++i)
            v.data()[10 * 4 + i] = 1000;
        const double c = 0.5;
        const TransferFunction ramp({{0, 0}, {1000, c}}, {{0, {1, 1, 1}}});
        const double expected = 255.0 * (1 - std::exp(-(1 + (1 - c) * std::log(1 - c) / c)));
        for (auto [dt, tolerance] : {std::pair{1.0, 0.25}, {0.25, 0.06}}) {
            for (double phase : {0.0, 0.1, 0.3, 0.5, 0.7, 0.95}) {
                RayCastSettings s;
                s.sampleDistance = dt;
                for (MarchKernel kernel : kernelsOfThisCpu()) {
                    s.kernel = kernel;
                    const Image img = render(v, ramp, slabCamera(10, dt, phase), 8, 4, s);
                    QVERIFY2(std::abs(img.at(3, 2, 0) - expected) <= tolerance * expected,
                             qPrintable(QString("dt %1 phase %2: %3 vs %4")
                                            .arg(dt).arg(phase).arg(img.at(3, 2, 0)).arg(expected)));
                }
            }
        }
    }

    void opacityUnitDistanceScalesOpacity() {
        const Volume slab = constantVolume({2, 2, 11}, 100);
        RayCastSettings s;
        s.sampleDistance = 0.5;
        s.opacityUnitDistance = 2.0; // 10 mm is 5 units
        const Image img = render(slab, constantTf(0.1), slabCamera(10, 0.5), 2, 2, s);
        QVERIFY(std::abs(img.at(0, 0, 0) - 255.0 * (1 - std::pow(0.9, 5))) <= 0.5 + 1e-3);
    }

    void earlyTerminationErrorIsBoundedByEpsilon() {
        const Volume slab = constantVolume({2, 2, 11}, 100);
        RayCastSettings s;
        s.sampleDistance = 0.5;
        s.background = {1, 1, 1};
        for (double eps : {0.005, 0.05}) {
            s.earlyTerminationEpsilon = eps;
            RayCastStats stats;
            const Image img = render(slab, TransferFunction({{0, 0.5}}, {{0, {0, 0, 0}}}), slabCamera(10, 0.5), 2, 2, s, &stats);
            // Exact: black slab over white, 2^-10 of white shows through.
            const double exact = 255.0 * std::pow(0.5, 10);
            QVERIFY2(std::abs(img.at(0, 0, 0) - exact) <= 255.0 * eps + 0.5,
                     qPrintable(QString::number(img.at(0, 0, 0))));
            QVERIFY(stats.samples < 4 * 20); // stopped before the far side
        }
    }

    void raysThatMissShowTheBackground() {
        const Volume v = constantVolume({4, 4, 4}, 100);
        Camera c;
        c.position = {100, 100, 10};
        c.focalPoint = {100, 100, 0};
        RayCastSettings s;
        s.background = {0.2, 0.4, 0.6};
        RayCastStats stats;
        const Image img = render(v, constantTf(1.0), c, 8, 8, s, &stats);
        QCOMPARE(stats.samples, int64_t(0));
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) {
                QCOMPARE(int(img.at(x, y, 0)), 51);
                QCOMPARE(int(img.at(x, y, 1)), 102);
                QCOMPARE(int(img.at(x, y, 2)), 153);
                QCOMPARE(int(img.at(x, y, 3)), 255);
            }
    }

    // Non-finite input that slipped past the doors (a zero spacing turned
    // to inf, a float step that overflowed, a NaN camera) is refused at the
    // caster's own door, never turned into a voxel index (it segfaulted).
    void nonFiniteInputIsRefusedNotMarched_data() {
        QTest::addColumn<int>("what");
        QTest::newRow("spacing inf") << 0;
        QTest::newRow("sample distance inf") << 1;
        QTest::newRow("camera NaN") << 2;
        QTest::newRow("sample distance 0") << 3;
    }
    void nonFiniteInputIsRefusedNotMarched() {
        QFETCH(int, what);
        Volume v = constantVolume({4, 4, 4}, 100);
        Camera c;
        c.position = {1.5, 1.5, 10};
        c.focalPoint = {1.5, 1.5, 0};
        RayCastSettings s;
        if (what == 0)
            v.spacing.x = INFINITY;
        if (what == 1)
            s.sampleDistance = INFINITY;
        if (what == 2)
            c.position.x = NAN;
        if (what == 3)
            s.sampleDistance = 0;
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument, render(v, constantTf(1.0), c, 8, 8, s));
    }

    // Along the axes, grazing faces and edges, into corners: all inside the
    // box [0, n-1], never a read outside the voxels (ASan watches).
    void axisGrazingAndCornerRays() {
        const Volume v = constantVolume({5, 6, 7}, 100);
        const double eps = 1e-12;
        struct Case { Vec3 from, to; bool parallel; int hit; }; // hit: 1 yes, 0 no, -1 a single point
        const Case cases[] = {
            {{2, 2.5, 50}, {2, 2.5, 0}, true, 1},   // along -z
            {{-50, 2.5, 3}, {0, 2.5, 3}, true, 1},  // along +x
            {{0, 0, 50}, {0, 0, 0}, false, 1},      // down the edge x = y = 0
            {{4, 5, 50}, {4, 5, 0}, false, 1},      // down the far edge
            {{-10, -10, -10}, {0, 0, 0}, false, -1}, // into the corner
            {{50, 50, 50}, {4, 5, 6}, false, -1},    // into the far corner
            {{2, -eps, 50}, {2, -eps, 0}, true, 0}, // just outside a face
        };
        for (const Case& k : cases) {
            Camera c;
            c.position = k.from;
            c.focalPoint = k.to;
            c.viewUp = std::abs(k.to.x - k.from.x) > 1 ? Vec3{0, 0, 1} : Vec3{0, 1, 0};
            c.parallel = k.parallel;
            c.parallelScale = 4;
            RayCastSettings s;
            s.sampleDistance = 0.37;
            const Image img = render(v, constantTf(0.3), c, 9, 9, s);
            QCOMPARE(int(img.at(4, 4, 3)), 255);
            if (k.hit >= 0)
                QCOMPARE(img.at(4, 4, 0) > 0, k.hit == 1);
        }
    }

    void cameraInsideTheVolume() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        Camera c;
        c.position = {0, 0, 0};
        c.focalPoint = {0, 50, 0};
        c.viewUp = {0, 0, 1};
        RayCastSettings s;
        s.sampleDistance = 2.0;
        RayCastStats stats;
        const Image img = render(v, TransferFunction::fromWindowLevel({50, 350}), c, 16, 16, s, &stats);
        QVERIFY(stats.samples > 0);
        QVERIFY(img.at(8, 8, 0) > 0); // soft tissue all around the camera
    }

    void volumesWithADimensionOfOne() {
        for (Dims d : {Dims{1, 8, 8}, Dims{8, 1, 8}, Dims{1, 1, 1}}) {
            const Volume v = constantVolume(d, 100);
            for (Vec3 from : {Vec3{20, 3, 3}, Vec3{3, 20, 3}, Vec3{3, 3, 20}, Vec3{15, 12, 9}}) {
                Camera c;
                c.position = from;
                c.focalPoint = {0, 3, 3};
                c.viewUp = std::abs(from.z - 3) > 1 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
                RayCastSettings s;
                s.sampleDistance = 0.5;
                const Image img = render(v, constantTf(0.5), c, 6, 6, s);
                QCOMPARE(int(img.at(3, 3, 3)), 255);
            }
        }
        // A plane of zero thickness contributes exactly the samples that land
        // on it: the central ray meets x = 0 at t = 20 = 40 dt, one sample of
        // opacity 1 - 0.5^0.5.
        const Volume plane = constantVolume({1, 8, 8}, 100);
        Camera c;
        c.position = {20, 3, 3};
        c.focalPoint = {0, 3, 3};
        c.viewUp = {0, 0, 1};
        RayCastSettings s;
        s.sampleDistance = 0.5;
        const Image img = render(plane, constantTf(0.5), c, 7, 7, s);
        QCOMPARE(int(img.at(3, 3, 0)), int(std::lround(255.0 * (1.0 - std::sqrt(0.5)))));
    }

    void emptySpaceSkippingNeverChangesAPixel() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const TransferFunction bone({{150, 0}, {400, 0.6}, {1000, 0.9}},
                                    {{150, {0.8, 0.3, 0.2}}, {1000, {1, 1, 0.9}}});
        const TransferFunction tfs[] = {TransferFunction::fromWindowLevel({50, 350}), bone};
        for (const TransferFunction& tf : tfs) {
            for (double az : {0.0, 33.0, 90.0}) {
                const Camera c = phantomCamera(v, az, 20, 1.5);
                RayCastSettings s;
                s.sampleDistance = 1.3;
                RayCastStats with, without;
                s.emptySpaceSkipping = true;
                const Image a = render(v, tf, c, 60, 40, s, &with);
                s.emptySpaceSkipping = false;
                const Image b = render(v, tf, c, 60, 40, s, &without);
                QVERIFY(a.rgba == b.rgba);
                QVERIFY(with.samples <= without.samples);
            }
        }
    }

    // A pick is where the marcher's own accumulated opacity reaches the
    // threshold, and both agree on which rays never get that opaque. A
    // post-classified sample stands for the half steps either side of it,
    // so it is within a step of where the reference's finely integrated
    // opacity crosses; pre-integrated, so is a sample between flat
    // segments, and a refined segment stops at its end, up to a step late.
    // The marcher's integration error moves the crossing by a further
    // fraction of a step (measured: at most 0.63 of a step
    // post-classified, 1.12 pre-integrated).
    void pickIsWithinAStepOfTheReference() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const MinMaxBlocks blocks(v);
        const TransferFunction bone({{150, 0}, {400, 0.6}, {1000, 0.9}},
                                    {{150, {0.8, 0.3, 0.2}}, {1000, {1, 1, 0.9}}});
        const TransferFunction ramp = TransferFunction::fromWindowLevel({50, 350});
        int hits = 0, misses = 0;
        for (const TransferFunction* tf : {&ramp, &bone}) {
            const PreparedTransferFunction prepared(*tf, v, blocks);
            for (Classification classification : {Classification::Post, Classification::Preintegrated}) {
                RayCastSettings s;
                s.sampleDistance = 1.3;
                s.classification = classification;
                const bool post = classification == Classification::Post;
                const double lowest = post ? -1.0 : -0.5, highest = post ? 1.0 : 1.25;
                for (double az : {0.0, 70.0}) {
                    const Camera c = phantomCamera(v, az, 20, 1.5);
                    for (int y = 2; y < 40; y += 6)
                        for (int x = 2; x < 60; x += 6) {
                            const auto cpu = CpuRayCaster(v, blocks).pick(c, 60, 40, x + 0.5, y + 0.5, prepared, s);
                            const auto ref = referencePick(v, blocks, c, 60, 40, x + 0.5, y + 0.5, *tf, s, {});
                            if (!ref) {
                                QVERIFY2(!cpu, qPrintable(QString("pixel %1,%2: a pick the reference has not").arg(x).arg(y)));
                                ++misses;
                                continue;
                            }
                            QVERIFY2(cpu, qPrintable(QString("pixel %1,%2: no pick, the reference's at %3").arg(x).arg(y).arg(*ref)));
                            const double late = (cpu->t - *ref) / s.sampleDistance;
                            QVERIFY2(late >= lowest && late <= highest,
                                     qPrintable(QString("pixel %1,%2: %3 vs %4 mm").arg(x).arg(y).arg(cpu->t).arg(*ref)));
                            const Ray ray = ViewRays(c, 60, 40).through(x + 0.5, y + 0.5);
                            QVERIFY(norm(cpu->point - (ray.origin + cpu->t * ray.direction)) < 1e-9);
                            ++hits;
                        }
                }
            }
        }
        QVERIFY2(hits >= 60 && misses >= 60, qPrintable(QString("%1 hits, %2 misses").arg(hits).arg(misses)));
    }

    // Every kernel agrees with the scalar one bit for bit, so a pixel does
    // not depend on which kernel, ROI or thread computed it.
    void packetKernelMatchesScalar() {
        FOVEA_SKIP_UNLESS_SIMD();
        const Volume v = makePhantom(PhantomSize::Tiny);
        const TransferFunction bone({{150, 0}, {400, 0.6}, {1000, 0.9}},
                                    {{150, {0.8, 0.3, 0.2}}, {1000, {1, 1, 0.9}}});
        for (const TransferFunction& tf : {TransferFunction::fromWindowLevel({50, 350}), bone}) {
            for (double az : {0.0, 33.0, 120.0}) {
                for (int rpp : {1, 4}) {
                    RayCastSettings s;
                    s.sampleDistance = 1.3;
                    s.raysPerPixel = rpp;
                    const Camera c = phantomCamera(v, az, 25, 1.5);
                    std::string why;
                    QVERIFY2(test::everyKernelGivesTheSameBytes(v, tf, c, 61, 40, s, &why), why.c_str());
                }
            }
        }
    }

    // Lanes of a packet walk their own samples; where they part (partial
    // blocks at the edges of an odd-sized volume, rays entering and leaving
    // at different steps, a sparse TF) each still equals the scalar ray.
    void packetLanesMatchScalarRaysOnPartialBlocks() {
        FOVEA_SKIP_UNLESS_SIMD();
        Volume odd({23, 17, 19});
        for (int64_t i = 0; i < odd.voxelCount(); ++i)
            odd.data()[i] = int16_t((i * 7919) % 1400 - 200);
        const TransferFunction bone({{150, 0}, {400, 0.6}, {1000, 0.9}},
                                    {{150, {0.8, 0.3, 0.2}}, {1000, {1, 1, 0.9}}});
        const TransferFunction ribs({{700, 0}, {850, 0.7}}, {{0, {0.9, 0.5, 0.2}}});
        const Volume tiny = makePhantom(PhantomSize::Tiny);
        for (const Volume* v : std::initializer_list<const Volume*>{&tiny, &odd}) {
            for (const TransferFunction& tf : {bone, ribs}) {
                for (double az : {0.0, 33.0, 120.0}) {
                    for (int rpp : {1, 4}) {
                        RayCastSettings s;
                        s.sampleDistance = 0.9;
                        s.raysPerPixel = rpp;
                        const Camera c = phantomCamera(*v, az, 25, 1.5);
                        RayCastStats stats;
                        render(*v, tf, c, 61, 40, s, &stats);
                        QVERIFY(stats.samples > 0);
                        std::string why;
                        QVERIFY2(test::everyKernelGivesTheSameBytes(*v, tf, c, 61, 40, s, &why), why.c_str());
                    }
                }
            }
        }
    }

    // A rectangle rendered on its own equals the same pixels of the whole view.
    void roiPixelsEqualTheWholeView() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const MinMaxBlocks blocks(v);
        const PreparedTransferFunction tf(TransferFunction::fromWindowLevel({50, 350}), v, blocks);
        const Camera c = phantomCamera(v, 20, 10, 1.5);
        const int w = 60, h = 40;
        std::vector<uint8_t> whole(size_t(w * h * 4), 0), part(size_t(w * h * 4), 0);
        const CpuRayCaster caster(v, blocks);
        caster.render(c, w, h, {0, 0, w, h}, tf, {}, whole.data(), w * 4);
        const PixelRect roi{13, 7, 29, 21};
        caster.render(c, w, h, roi, tf, {}, part.data(), w * 4);
        for (int y = roi.y; y < roi.y + roi.height; ++y)
            for (int x = roi.x; x < roi.x + roi.width; ++x)
                for (int ch = 0; ch < 4; ++ch)
                    QCOMPARE(part[size_t((y * w + x) * 4 + ch)], whole[size_t((y * w + x) * 4 + ch)]);
    }

    void identicalBytesForAnyThreadCount() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const Camera c = phantomCamera(v, 30, 20, 1.5);
        RayCastSettings s;
        s.sampleDistance = 1.1;
        s.raysPerPixel = 4;
        s.threads = 1;
        const Image one = render(v, TransferFunction::fromWindowLevel({50, 350}), c, 45, 30, s);
        for (int threads : {2, 3, 8}) {
            s.threads = threads;
            const Image many = render(v, TransferFunction::fromWindowLevel({50, 350}), c, 45, 30, s);
            QVERIFY2(one.rgba == many.rgba, qPrintable(QString("%1 threads differ").arg(threads)));
        }
    }

    void rendersOnlyTheRequestedPixels() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const MinMaxBlocks blocks(v);
        const PreparedTransferFunction tf(TransferFunction::fromWindowLevel({50, 350}), v, blocks);
        const Camera c = phantomCamera(v, 0, 0, 1.0);
        std::vector<uint8_t> rgba(32 * 32 * 4, 7);
        RayCastSettings s;
        const RayCastStats stats =
            CpuRayCaster(v, blocks).render(c, 32, 32, {10, 12, 5, 4}, tf, s, rgba.data(), 32 * 4);
        QCOMPARE(stats.rays, int64_t(20));
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x) {
                const bool inside = x >= 10 && x < 15 && y >= 12 && y < 16;
                QCOMPARE(rgba[size_t((y * 32 + x) * 4 + 3)] == 255, inside);
            }
    }

    void cancelledBeforeStartRendersNothing() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const MinMaxBlocks blocks(v);
        const PreparedTransferFunction tf(TransferFunction::fromWindowLevel({50, 350}), v, blocks);
        std::vector<uint8_t> rgba(16 * 16 * 4, 7);
        std::atomic<bool> cancel{true};
        const RayCastStats stats = CpuRayCaster(v, blocks).render(
            phantomCamera(v, 0, 0, 1), 16, 16, {0, 0, 16, 16}, tf, {}, rgba.data(), 16 * 4, &cancel);
        QVERIFY(stats.cancelled);
        QVERIFY(std::all_of(rgba.begin(), rgba.end(), [](uint8_t b) { return b == 7; }));
    }

    // One visible block in the middle of a 9^3-block grid: the clear cubes
    // that start at a corner grow toward it until they would reach it, and
    // away from it until the edge of the grid (capped at 255).
    void octantDistancesAreLargestClearCubes() {
        constexpr int B = MinMaxBlocks::BlockCells;
        Volume v = constantVolume({9 * B + 1, 9 * B + 1, 9 * B + 1}, 0);
        const int64_t centre = 4 * B + B / 2;
        v.data()[v.grid().index(centre, centre, centre)] = 500;
        const MinMaxBlocks blocks(v);
        const ClassificationTable table(TransferFunction({{0, 0}, {100, 1}}, {{0, {1, 1, 1}}}), v.valueMap,
                                        blocks.storedMin(), blocks.storedMax());
        const EmptySpaceMap map(blocks, table);
        QCOMPARE(map.visibleBlockCount(), int64_t(1));
        const int64_t corner = blocks.blockIndex(0, 0, 0);
        QCOMPARE(int(map.distanceAt(corner, 7)), 4);   // +x+y+z: blocks 0..3 clear, 4 is not
        QCOMPARE(int(map.distanceAt(corner, 0)), 255); // -x-y-z: off the grid at once
        QCOMPARE(int(map.distanceAt(corner, 1)), 255); // +x only: the cube leaves the grid in y, z
        const int64_t beside = blocks.blockIndex(3, 4, 4);
        QCOMPARE(int(map.distanceAt(beside, 1)), 1);   // toward the visible block
        QCOMPARE(int(map.distanceAt(beside, 0)), 255); // away from it
        for (int o = 0; o < 8; ++o)
            QCOMPARE(int(map.distanceAt(blocks.blockIndex(4, 4, 4), o)), 0);
    }

    void minMaxBlocksCoverTheApron() {
        constexpr int B = MinMaxBlocks::BlockCells;
        Volume v = constantVolume({2 * B + 1, B + 1, B + 1}, 0);
        v.data()[v.grid().index(B, B / 2, B / 2)] = 500; // on the face blocks 0 and 1 share in x
        const MinMaxBlocks blocks(v);
        QCOMPARE(blocks.blockDims(), (Dims{2, 1, 1}));
        QCOMPARE(int(blocks.maxAt(0)), 500);
        QCOMPARE(int(blocks.maxAt(1)), 500);
        QCOMPARE(blocks.storedMin(), 0);
        QCOMPARE(blocks.storedMax(), 500);
    }
};

QTEST_GUILESS_MAIN(TestCpuRayCaster)
#include "tst_cpuraycaster.moc"
