// Gradient shading (docs/DESIGN.md, "Shading"): the normal from central
// differences is exact for planes on every axis and obliquely, with
// anisotropic spacing and a rotated direction matrix; a sphere follows
// Lambert's law; flat regions are lit as if facing the light, never NaN;
// the packet kernel shades bit for bit as the scalar one, on any number of
// threads; and the CPU pass stays close to the double-precision reference.

#include "CpuRayCaster.h"
#include "Phantom.h"
#include "RayMarch.h"
#include "RenderCheck.h"
#include "ReferenceRenderer.h"
#include "Shading.h"

#include <QTest>

#include <array>
#include <cmath>
#include <utility>
#include <vector>

using namespace fovea;
using fovea::test::rotation;

namespace {

Shading vtkDefaults() {
    Shading s;
    s.enabled = true;
    return s;
}

// v(i, j, k) = 1000 + a i + b j + c k: a plane family, linear in index space.
Volume linearVolume(Dims dims, Vec3 slope, Vec3 spacing, const Mat3& direction) {
    Volume v(dims);
    v.spacing = spacing;
    v.direction = direction;
    for (int64_t k = 0; k < dims.z; ++k)
        for (int64_t j = 0; j < dims.y; ++j)
            for (int64_t i = 0; i < dims.x; ++i)
                v.data()[i + dims.x * (j + dims.y * k)] =
                    int16_t(1000 + slope.x * double(i) + slope.y * double(j) + slope.z * double(k));
    return v;
}

Camera lookingAlong(Vec3 fromDirection, Vec3 centre, double distance) {
    Camera c;
    c.focalPoint = centre;
    c.position = centre + distance * normalized(fromDirection);
    const Vec3 d = normalized(fromDirection);
    c.viewUp = std::abs(d.z) < 0.9 ? Vec3{0, 0, 1} : Vec3{0, 1, 0};
    return c;
}

using test::Image;
using test::phantomCamera;

Image render(const Volume& v, const TransferFunction& tf, const Camera& camera, int w, int h,
             const RayCastSettings& s) {
    return test::renderCpu(v, tf, camera, w, h, s);
}


TransferFunction boneTf() {
    return TransferFunction({{150, 0}, {400, 0.6}, {1000, 0.9}}, {{150, {0.8, 0.3, 0.2}}, {1000, {1, 1, 0.9}}});
}

} // namespace

class TestShading : public QObject {
    Q_OBJECT
  private slots:
    // The world normal of v = a i + b j + c k is D (a/sx, b/sy, c/sz); the
    // kernel's diffuse and specular terms follow from it to float precision,
    // inside the volume and on its faces (one-sided differences).
    void aPlaneNormalIsExact_data() {
        QTest::addColumn<Vec3>("slope");
        QTest::addColumn<bool>("rotated");
        QTest::newRow("x") << Vec3{40, 0, 0} << false;
        QTest::newRow("y") << Vec3{0, 40, 0} << false;
        QTest::newRow("z") << Vec3{0, 0, 40} << false;
        QTest::newRow("oblique") << Vec3{12, -25, 31} << false;
        QTest::newRow("x, rotated") << Vec3{40, 0, 0} << true;
        QTest::newRow("oblique, rotated") << Vec3{12, -25, 31} << true;
    }
    void aPlaneNormalIsExact() {
        QFETCH(Vec3, slope);
        QFETCH(bool, rotated);
        const Vec3 spacing{0.7, 1.3, 2.1};
        const Mat3 direction = rotated ? rotation({1, 2, 3}, 37) : Mat3{};
        const Volume v = linearVolume({9, 8, 7}, slope, spacing, direction);
        const MinMaxBlocks blocks(v);
        const Vec3 perMm{slope.x / spacing.x, slope.y / spacing.y, slope.z / spacing.z};
        const Vec3 normal = normalized(direction * perMm);
        for (const Vec3 from : {Vec3{0, 0, 1}, Vec3{1, 0, 0}, Vec3{0.3, -0.8, 0.5}, Vec3{-1, 1, 1}}) {
            const Camera camera = lookingAlong(from, {3, 3, 3}, 50);
            const Shading shading = vtkDefaults();
            const ShadingFrame frame =
                shadingFrame(shading, camera, v, double(blocks.storedMax()) - double(blocks.storedMin()));
            const MarchShading floats = marchShading(frame);
            MarchContext c = marchGeometry(v);
            c.shading = &floats;
            const double cosine = std::abs(dot(normal, normalized(camera.position - camera.focalPoint)));
            const double diffuse = shading.ambient + shading.diffuse * cosine;
            const double specular = shading.specular * std::pow(cosine, shading.specularPower);
            const int64_t cells[][3] = {{3, 3, 3}, {0, 0, 0}, {7, 6, 5}, {0, 6, 2}};
            const float fractions[][3] = {{0.25f, 0.5f, 0.75f}, {0, 0, 0}, {1, 1, 1}, {0.5f, 0.1f, 0.9f}};
            for (const auto& cell : cells)
                for (const auto& f : fractions) {
                    const SampleShade s = shadeSample(c, cell, f);
                    QVERIFY2(std::abs(double(s.diffuseFactor) - diffuse) < 2e-6 && std::abs(double(s.specular) - specular) < 2e-6,
                             qPrintable(QString("diffuse %1 vs %2, specular %3 vs %4")
                                            .arg(s.diffuseFactor).arg(diffuse).arg(s.specular).arg(specular)));
                }
            // The double-precision model agrees, from the same index gradient.
            const ShadeFactors exact = shadeFromGradient(frame, slope);
            QVERIFY(std::abs(exact.diffuseFactor - diffuse) < 1e-12 && std::abs(exact.specular - specular) < 1e-12);
        }
    }

    // A whole specular power is raised by squaring, within 2e-5 of pow()
    // for every power a scene allows (the table it replaces: 1.2e-4).
    void aWholePowerIsRaisedBySquaring() {
        for (int n = 1; n <= 128; ++n)
            for (int i = 0; i <= 1000; ++i) {
                const float x = float(i) / 1000.0f;
                const double exact = std::pow(double(x), n);
                QVERIFY2(std::abs(double(raiseWhole(x, n)) - exact) < 2e-5, qPrintable(QString("%1^%2").arg(x).arg(n)));
            }
        Shading shading = vtkDefaults();
        const Camera camera = lookingAlong({0, 0, 1}, {0, 0, 0}, 50);
        QCOMPARE(marchShading(shadingFrame(shading, camera, Mat3{}, {1, 1, 1}, 100)).wholePower, 10);
        shading.specularPower = 12.5;
        QCOMPARE(marchShading(shadingFrame(shading, camera, Mat3{}, {1, 1, 1}, 100)).wholePower, 0);
    }

    // The gradient is the difference of the trilinear field one voxel either
    // side along each axis (what the GL pass computes), clamped into the
    // volume and divided by the distance spanned: inside, where it is taken
    // from the voxels' central differences, and next to faces along one axis
    // or several, where the other axes keep the cell's rule. On noise, where
    // any mix-up would show.
    void theGradientIsTheTrilinearFieldsDifference() {
        Volume v({9, 8, 7});
        for (int64_t i = 0; i < v.voxelCount(); ++i)
            v.data()[i] = int16_t((i * 7919) % 1400 - 200);
        const MarchContext c = marchGeometry(v);
        const Dims n = v.dims();
        const double upper[3] = {double(n.x - 1), double(n.y - 1), double(n.z - 1)};
        auto field = [&](const std::array<double, 3>& q) {
            int64_t i[3];
            double f[3];
            for (size_t a = 0; a < 3; ++a) {
                i[a] = std::min(int64_t(q[a]), int64_t(upper[a]) - 1);
                f[a] = q[a] - double(i[a]);
            }
            double sum = 0;
            for (int corner = 0; corner < 8; ++corner) {
                const int dx = corner & 1, dy = (corner >> 1) & 1, dz = corner >> 2;
                sum += (dx ? f[0] : 1 - f[0]) * (dy ? f[1] : 1 - f[1]) * (dz ? f[2] : 1 - f[2]) *
                       double(v.at(i[0] + dx, i[1] + dy, i[2] + dz));
            }
            return sum;
        };
        for (const auto& [cell, f] : std::vector<std::pair<std::array<int64_t, 3>, std::array<float, 3>>>{
                 {{1, 1, 1}, {0.25f, 0.5f, 0.75f}}, {{3, 2, 1}, {0.9f, 0.1f, 0.4f}}, {{5, 5, 4}, {0, 0, 0}},
                 {{2, 4, 3}, {0.5f, 0.5f, 0.5f}}, {{0, 3, 2}, {0.3f, 0.6f, 0.2f}}, {{7, 3, 2}, {0.8f, 0.6f, 0.2f}},
                 {{3, 6, 2}, {0.4f, 1, 0.7f}}, {{4, 3, 5}, {0.1f, 0.2f, 0.9f}}, {{0, 0, 0}, {0, 0, 0}},
                 {{7, 6, 5}, {1, 1, 1}}, {{0, 6, 3}, {0.5f, 0.5f, 0.5f}}}) {
            float g[3];
            shadingGradient(c, cell.data(), f.data(), g);
            const std::array<double, 3> p = {double(cell[0]) + double(f[0]), double(cell[1]) + double(f[1]),
                                             double(cell[2]) + double(f[2])};
            for (size_t a = 0; a < 3; ++a) {
                std::array<double, 3> hi = p, lo = p;
                hi[a] = std::min(p[a] + 1, upper[a]);
                lo[a] = std::max(p[a] - 1, 0.0);
                const double expected = (field(hi) - field(lo)) / (hi[a] - lo[a]);
                QVERIFY2(std::abs(double(g[a]) - expected) < 1e-3,
                         qPrintable(QString("cell %1 %2 %3, axis %4: %5 vs %6")
                                        .arg(cell[0]).arg(cell[1]).arg(cell[2]).arg(a).arg(g[a]).arg(expected)));
            }
        }
    }

    // Gradient opacity: the factor follows the piecewise-linear function of
    // the magnitude in TF units per mm (here the value map doubles stored
    // units), exactly at the plane's one magnitude, lit or not.
    void gradientOpacityFollowsTheMagnitude() {
        const Vec3 spacing{0.7, 1.3, 2.1};
        Volume v = linearVolume({9, 8, 7}, {12, -25, 31}, spacing, rotation({1, 2, 3}, 37));
        v.valueMap.scale = 2;
        const MinMaxBlocks blocks(v);
        const double magnitude = 2 * norm(Vec3{12 / 0.7, -25 / 1.3, 31 / 2.1}); // HU per mm
        for (const bool lit : {true, false}) {
            Shading shading = vtkDefaults();
            shading.enabled = lit;
            shading.gradientOpacity = {{0, 0.1}, {magnitude * 0.5, 0.3}, {magnitude * 2, 0.9}};
            const double expected = 0.3 + (0.9 - 0.3) * (magnitude - magnitude * 0.5) / (magnitude * 1.5);
            const ShadingFrame frame = shadingFrame(shading, lookingAlong({0, 0, 1}, {3, 3, 3}, 50), v,
                                                    double(blocks.storedMax()) - double(blocks.storedMin()));
            const MarchShading floats = marchShading(frame);
            MarchContext c = marchGeometry(v);
            c.shading = &floats;
            const int64_t cell[3] = {3, 3, 3};
            const float f[3] = {0.25f, 0.5f, 0.75f};
            const SampleShade s = shadeSample(c, cell, f);
            QVERIFY2(std::abs(double(s.opacityFactor) - expected) < 1e-3,
                     qPrintable(QString("%1 vs %2").arg(s.opacityFactor).arg(expected)));
            QCOMPARE(shadeFromGradient(frame, {12, -25, 31}).opacityFactor, expected);
            if (!lit)
                QVERIFY(s.diffuseFactor == 1.0f && s.specular == 0.0f);
        }
        // A factor of 0 everywhere hides everything: only the background is left.
        Shading hidden;
        hidden.gradientOpacity = {{0, 0}};
        RayCastSettings settings;
        settings.sampleDistance = 0.5;
        settings.shading = hidden;
        settings.background = {0, 0.5, 0};
        const Image img = render(v, TransferFunction({{0, 1}}, {{0, {1, 1, 1}}}), phantomCamera(v, 30, 20, 1), 16, 16,
                                 settings);
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x)
                QVERIFY(img.at(x, y, 0) == 0 && img.at(x, y, 1) == 128);
    }

    // An opaque sphere seen head-on: each pixel shows (ambient + diffuse cos
    // + specular cos^p) of its white surface, cos = sqrt(1 - (rho / R)^2),
    // rho the pixel's distance from the sphere's centre in the image plane.
    void aSphereFollowsLambert_data() {
        QTest::addColumn<Vec3>("from");
        QTest::newRow("front") << Vec3{0, 0, 1};
        QTest::newRow("side") << Vec3{1, 0, 0};
        QTest::newRow("oblique") << Vec3{1, -1, 1};
        QTest::newRow("from below") << Vec3{-0.2, 0.4, -1};
    }
    void aSphereFollowsLambert() {
        QFETCH(Vec3, from);
        constexpr int N = 64;
        constexpr double R = 22;
        Volume v({N, N, N});
        const double centre = (N - 1) / 2.0;
        for (int64_t k = 0; k < N; ++k)
            for (int64_t j = 0; j < N; ++j)
                for (int64_t i = 0; i < N; ++i) {
                    const double r = norm(Vec3{double(i) - centre, double(j) - centre, double(k) - centre});
                    v.data()[i + N * (j + N * k)] = int16_t(std::lround(1000 * std::clamp((R - r) / 4 + 0.5, 0.0, 1.0)));
                }
        const TransferFunction tf({{0, 0}, {480, 0}, {520, 1}}, {{0, {1, 1, 1}}});
        Camera camera = lookingAlong(from, {centre, centre, centre}, 200);
        camera.parallel = true;
        camera.parallelScale = 32;
        RayCastSettings s;
        s.sampleDistance = 0.25;
        s.opacityUnitDistance = 0.01;
        s.shading = vtkDefaults();
        const int size = 128;
        const Image img = render(v, tf, camera, size, size, s);
        const double mmPerPixel = 2 * camera.parallelScale / size;
        double worst = 0;
        int checked = 0;
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                const double rho = mmPerPixel * std::hypot(x + 0.5 - size / 2.0, y + 0.5 - size / 2.0);
                if (rho > 0.8 * R)
                    continue;
                const double cosine = std::sqrt(1 - (rho / R) * (rho / R));
                const double expected = std::min(0.1 + 0.7 * cosine + 0.2 * std::pow(cosine, 10), 1.0);
                worst = std::max(worst, std::abs(img.at(x, y, 0) / 255.0 - expected));
                ++checked;
            }
        qInfo("%d pixels, worst |shaded - Lambert| %.4f", checked, worst);
        QVERIFY(checked > 1000);
        QVERIFY2(worst < 0.015, qPrintable(QString::number(worst))); // measured 0.005
    }

    // A flat region is lit as if it faced the light: (ambient + diffuse)
    // times its colour, no specular, no NaN. A constant volume is all flat.
    void flatRegionsFaceTheLight() {
        Volume v({12, 10, 8});
        std::fill(v.data(), v.data() + v.voxelCount(), int16_t(300));
        const TransferFunction tf({{0, 1}}, {{0, {0.5, 1, 0.25}}});
        RayCastSettings s;
        s.sampleDistance = 0.5;
        s.opacityUnitDistance = 0.01;
        s.shading = vtkDefaults();
        const Image img = render(v, tf, phantomCamera(v, 30, 20, 1.0), 32, 32, s);
        const int centre = 16;
        QCOMPARE(int(img.at(centre, centre, 0)), 102); // 0.8 * 0.5 * 255
        QCOMPARE(int(img.at(centre, centre, 1)), 204); // 0.8 * 1.0 * 255
        // And the model itself, at a zero gradient:
        const ShadingFrame frame = shadingFrame(vtkDefaults(), Camera{}, v, 100);
        const ShadeFactors zero = shadeFromGradient(frame, {0, 0, 0});
        QCOMPARE(zero.diffuseFactor, 0.8);
        QCOMPARE(zero.specular, 0.0);
        QVERIFY(std::isfinite(shadeFromGradient(frame, {1e-300, 0, 0}).diffuseFactor));
    }

    // Lanes inside the volume are shaded eight at once, lanes next to a face
    // one by one: both give the scalar kernel's bytes, on the phantom and on
    // an odd-sized noise volume whose samples are near faces everywhere.
    void packetKernelShadesAsTheScalarOne_data() {
        QTest::addColumn<bool>("noise");
        QTest::addColumn<bool>("gradientOpacity");
        QTest::addColumn<double>("specularPower"); // whole: raised by squaring; else: the table
        QTest::newRow("phantom") << false << false << 10.0;
        QTest::newRow("odd-sized noise") << true << false << 10.0;
        QTest::newRow("phantom, gradient opacity") << false << true << 10.0;
        QTest::newRow("odd-sized noise, gradient opacity") << true << true << 10.0;
        QTest::newRow("phantom, tabulated power") << false << false << 12.5;
        QTest::newRow("odd-sized noise, tabulated power") << true << false << 12.5;
    }
    void packetKernelShadesAsTheScalarOne() {
        QFETCH(bool, noise);
        QFETCH(bool, gradientOpacity);
        QFETCH(double, specularPower);
        FOVEA_SKIP_UNLESS_SIMD();
        Volume odd({13, 9, 11});
        for (int64_t i = 0; i < odd.voxelCount(); ++i)
            odd.data()[i] = int16_t((i * 7919) % 1400 - 200);
        const Volume v = noise ? std::move(odd) : makePhantom(PhantomSize::Tiny);
        for (const TransferFunction& tf : {TransferFunction::fromWindowLevel({50, 350}), boneTf()})
            for (double az : {0.0, 33.0, 120.0})
                for (int rpp : {1, 4}) {
                    RayCastSettings s;
                    s.sampleDistance = 1.3;
                    s.raysPerPixel = rpp;
                    s.shading = vtkDefaults();
                    s.shading.specularPower = specularPower;
                    if (gradientOpacity)
                        s.shading.gradientOpacity = {{0, 0}, {20, 0.2}, {200, 1}};
                    const Camera c = phantomCamera(v, az, 25, 1.5);
                    std::string why;
                    QVERIFY2(test::everyKernelGivesTheSameBytes(v, tf, c, 61, 40, s, &why), why.c_str());
                    s.kernel = MarchKernel::Scalar;
                    const Image scalar = render(v, tf, c, 61, 40, s);
                    s.shading = Shading{};
                    QVERIFY(render(v, tf, c, 61, 40, s).rgba != scalar.rgba); // shading shows
                }
    }

    void identicalBytesForAnyThreadCount() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const Camera c = phantomCamera(v, 30, 20, 1.5);
        RayCastSettings s;
        s.sampleDistance = 1.1;
        s.raysPerPixel = 4;
        s.shading = vtkDefaults();
        s.shading.specularPower = 30;
        s.threads = 1;
        const Image one = render(v, boneTf(), c, 45, 30, s);
        for (int threads : {2, 3, 8}) {
            s.threads = threads;
            QVERIFY(render(v, boneTf(), c, 45, 30, s).rgba == one.rgba);
        }
    }

    // Shading in the CPU pass's floats against the reference's doubles.
    void theCpuPassMatchesTheShadedReference() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const MinMaxBlocks blocks(v);
        const Camera c = phantomCamera(v, 40, 20, 1.5);
        RayCastSettings s;
        s.sampleDistance = 0.5;
        s.shading = vtkDefaults();
        const Image cpu = render(v, boneTf(), c, 60, 40, s);
        ReferenceSettings reference;
        reference.raysPerPixel = 1;
        const FloatImage truth = renderReference(v, blocks, c, 60, 40, boneTf(), s, reference);
        const ImageError e = compareToReference(cpu.rgba.data(), 60 * 4, truth, {0, 0, 60, 40});
        RayCastSettings unshaded = s;
        unshaded.shading.enabled = false;
        const FloatImage flat = renderReference(v, blocks, c, 60, 40, boneTf(), unshaded, reference);
        const ImageError change = compareToReference(cpu.rgba.data(), 60 * 4, flat, {0, 0, 60, 40});
        qInfo("shaded CPU vs shaded reference %.2f dB; vs the unshaded reference %.2f dB", e.psnr, change.psnr);
        QVERIFY(e.psnr > 40);
        QVERIFY(change.psnr < e.psnr - 10); // the reference shades too
    }
};

QTEST_GUILESS_MAIN(TestShading)
#include "tst_shading.moc"
