#include "SliceImage.h"

#include "RenderCheck.h"

#include <QTest>
#include <cmath>
#include <vector>

Q_DECLARE_METATYPE(fovea::Blend)
Q_DECLARE_METATYPE(fovea::SliceInterpolation)

using namespace fovea;

namespace {

Mat3 columns(Vec3 i, Vec3 j, Vec3 k) {
    Mat3 m;
    for (int r = 0; r < 3; ++r) {
        m.m[r][0] = i[r];
        m.m[r][1] = j[r];
        m.m[r][2] = k[r];
    }
    return m;
}

// Every voxel holds a code of its own index, so a pixel says which voxel it shows.
Volume codedVolume(Dims d, Vec3 spacing) {
    Volume v(d);
    for (int64_t k = 0; k < d.z; ++k)
        for (int64_t j = 0; j < d.y; ++j)
            for (int64_t i = 0; i < d.x; ++i)
                v.data()[v.grid().index(i, j, k)] = int16_t(i + 10 * j + 100 * k);
    v.spacing = spacing;
    return v;
}

std::vector<uint8_t> draw(const Volume& v, const SliceAxes& axes, int64_t slice,
                          const SliceViewport& vp, WindowLevel w, SliceInterpolation interpolation,
                          int width, int height, const SliceSlab& slab = {}) {
    std::vector<uint8_t> grey(size_t(width * height), 7);
    renderSlice(v, axes, slice, vp, w, interpolation, grey.data(), width, width, height, slab);
    return grey;
}


} // namespace

class TestSliceImage : public QObject {
    Q_OBJECT
  private slots:
    // No navigation is the fitted view; zooming about a pixel keeps the slice
    // point under it and divides the mm per pixel; the zoom is clamped.
    void navigationZoomsAboutAPixelAndPans() {
        const SliceViewport fitted{0.8, -12.5, 3.25};
        const SliceViewport same = navigate(fitted, 300, 200, {});
        QCOMPARE(same.mmPerPixel, fitted.mmPerPixel); // to the bit: an unnavigated slice is today's
        QCOMPARE(same.leftMm, fitted.leftMm);
        QCOMPARE(same.topMm, fitted.topMm);
        const SliceNavigation z = zoomedAbout(fitted, 300, 200, {}, 2.0, 70, 150);
        const SliceViewport a = navigate(fitted, 300, 200, z);
        QCOMPARE(a.mmPerPixel, 0.4);
        QVERIFY(std::abs((a.leftMm + 70 * a.mmPerPixel) - (fitted.leftMm + 70 * fitted.mmPerPixel)) < 1e-9);
        QVERIFY(std::abs((a.topMm + 150 * a.mmPerPixel) - (fitted.topMm + 150 * fitted.mmPerPixel)) < 1e-9);
        SliceNavigation panned = z;
        panned.panRightMm += 5;
        QVERIFY(std::abs(navigate(fitted, 300, 200, panned).leftMm - (a.leftMm + 5)) < 1e-9);
        QCOMPARE(zoomedAbout(fitted, 300, 200, {}, 1e6, 0, 0).zoom, SliceNavigation::MaxZoom);
        QCOMPARE(zoomedAbout(fitted, 300, 200, {}, 1e-6, 0, 0).zoom, SliceNavigation::MinZoom);
    }

    // LPS volume: the radiological layout straight from the index axes.
    void axesOfAnLpsVolume() {
        const Mat3 identity;
        const SliceAxes axial = sliceAxes(identity, SliceOrientation::Axial);
        QCOMPARE(axial.normal, 2);
        QCOMPARE(axial.right, 0);
        QCOMPARE(axial.down, 1);
        QVERIFY(!axial.rightFlipped && !axial.downFlipped);
        const SliceAxes coronal = sliceAxes(identity, SliceOrientation::Coronal);
        QCOMPARE(coronal.normal, 1);
        QCOMPARE(coronal.right, 0);
        QCOMPARE(coronal.down, 2);
        QVERIFY(!coronal.rightFlipped && coronal.downFlipped); // superior (+k) at the top
        const SliceAxes sagittal = sliceAxes(identity, SliceOrientation::Sagittal);
        QCOMPARE(sagittal.normal, 0);
        QCOMPARE(sagittal.right, 1);
        QCOMPARE(sagittal.down, 2);
        QVERIFY(!sagittal.rightFlipped && sagittal.downFlipped);
        const VolumeGeometry g;
        QCOMPARE(edgeLetters(g, axial), (EdgeLetters{"R", "L", "A", "P"}));
        QCOMPARE(edgeLetters(g, coronal), (EdgeLetters{"R", "L", "S", "I"}));
        QCOMPARE(edgeLetters(g, sagittal), (EdgeLetters{"A", "P", "S", "I"}));
    }

    // A sagittal acquisition (i toward posterior, j toward inferior, k
    // toward the patient's left) and a RAS-stored one still read the same way.
    void axesFollowTheDirectionMatrix() {
        const Mat3 sagittalStack = columns({0, 1, 0}, {0, 0, -1}, {1, 0, 0});
        const SliceAxes axial = sliceAxes(sagittalStack, SliceOrientation::Axial);
        QCOMPARE(axial.normal, 1);
        QCOMPARE(axial.right, 2);
        QCOMPARE(axial.down, 0);
        QVERIFY(!axial.rightFlipped && !axial.downFlipped);
        const SliceAxes sagittal = sliceAxes(sagittalStack, SliceOrientation::Sagittal);
        QCOMPARE(sagittal.normal, 2);
        QCOMPARE(sagittal.right, 0);
        QCOMPARE(sagittal.down, 1);
        QVERIFY(!sagittal.rightFlipped && !sagittal.downFlipped);
        const Mat3 ras = columns({-1, 0, 0}, {0, -1, 0}, {0, 0, 1});
        const SliceAxes rasAxial = sliceAxes(ras, SliceOrientation::Axial);
        QVERIFY(rasAxial.rightFlipped && rasAxial.downFlipped);
        VolumeGeometry g;
        g.direction = ras;
        QCOMPARE(screenRight(g, rasAxial), (Vec3{1, 0, 0}));
        QCOMPARE(screenDown(g, rasAxial), (Vec3{0, 1, 0}));
    }

    // The fitted slice fills the view along one axis, is centred on the
    // other and keeps square millimetres; screen and index map both ways.
    void fitAndMappingRoundTrip() {
        const Volume v = codedVolume({8, 5, 4}, {0.5, 1.0, 2.0});
        const VolumeGeometry g = v.geometry();
        for (SliceOrientation o : AllSliceOrientations) {
            const SliceAxes axes = sliceAxes(g.direction, o);
            const SliceViewport vp = fitSlice(g, axes, 200, 120);
            const auto first = sliceScreenOf(g, axes, vp, {-0.5, -0.5, -0.5});
            const auto last = sliceScreenOf(g, axes, vp, {7.5, 4.5, 3.5});
            const double x0 = std::min(first[0], last[0]), x1 = std::max(first[0], last[0]);
            const double y0 = std::min(first[1], last[1]), y1 = std::max(first[1], last[1]);
            QVERIFY(x0 >= -1e-9 && x1 <= 200 + 1e-9 && y0 >= -1e-9 && y1 <= 120 + 1e-9);
            QVERIFY(std::abs(x1 - x0 - 200) < 1e-9 || std::abs(y1 - y0 - 120) < 1e-9);
            QVERIFY(std::abs((x0 + x1) / 2 - 100) < 1e-9 && std::abs((y0 + y1) / 2 - 60) < 1e-9);
            const Vec3 p = sliceIndexAt(g, axes, vp, 2.0, 37.25, 81.5);
            const auto back = sliceScreenOf(g, axes, vp, p);
            QVERIFY(std::abs(back[0] - 37.25) < 1e-9 && std::abs(back[1] - 81.5) < 1e-9);
            QCOMPARE(p[axes.normal], 2.0);
        }
    }

    // Nearest: every pixel shows the voxel under its centre, black outside;
    // the window maps the code 0..255 straight through.
    void nearestShowsTheVoxelUnderEachPixel() {
        const Volume v = codedVolume({6, 5, 2}, {1.0, 1.5, 2.0});
        const VolumeGeometry g = v.geometry();
        const WindowLevel straight{127.5, 255};
        for (SliceOrientation o : AllSliceOrientations) {
            const SliceAxes axes = sliceAxes(g.direction, o);
            const SliceViewport vp = fitSlice(g, axes, 41, 33);
            const std::vector<uint8_t> grey =
                draw(v, axes, 1, vp, straight, SliceInterpolation::Nearest, 41, 33);
            int inside = 0;
            for (int y = 0; y < 33; ++y)
                for (int x = 0; x < 41; ++x) {
                    const Vec3 p = sliceIndexAt(g, axes, vp, 1, x + 0.5, y + 0.5);
                    int expected = 0;
                    if (p.x >= -0.5 && p.x < 5.5 && p.y >= -0.5 && p.y < 4.5 && p.z >= -0.5 &&
                        p.z < 1.5) {
                        expected =
                            int(std::lround(p.x) + 10 * std::lround(p.y) + 100 * std::lround(p.z));
                        ++inside;
                    }
                    QCOMPARE(int(grey[size_t(y * 41 + x)]), expected);
                }
            QVERIFY(inside > 41 * 33 / 4);
        }
    }

    // Linear: bilinear between the four voxels around the pixel centre
    // within the slice (the code is linear in i and j, so exactly that).
    void linearInterpolatesWithinTheSlice() {
        const Volume v = codedVolume({6, 5, 3}, {1, 1, 1});
        const VolumeGeometry g = v.geometry();
        const SliceAxes axes = sliceAxes(g.direction, SliceOrientation::Axial);
        const SliceViewport vp{0.25, 0.0, 0.0};
        const std::vector<uint8_t> grey =
            draw(v, axes, 2, vp, {127.5, 255}, SliceInterpolation::Linear, 20, 16);
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 20; ++x) {
                const double i = (x + 0.5) * 0.25, j = (y + 0.5) * 0.25;
                QCOMPARE(int(grey[size_t(y * 20 + x)]), int(std::floor(i + 10 * j + 200 + 0.5)));
            }
    }

    // The window's ramp: black below level - width / 2, white above level + width / 2.
    void theWindowRampsThroughTheValueMap() {
        Volume v({3, 1, 1});
        v.data()[0] = 0;
        v.data()[1] = 100;
        v.data()[2] = 200;
        v.valueMap = {2.0, -1000.0}; // values -1000, -800, -600
        const SliceAxes axes = sliceAxes(v.direction, SliceOrientation::Axial);
        const SliceViewport vp{1.0, -0.5, -0.5};
        const std::vector<uint8_t> grey =
            draw(v, axes, 0, vp, {-800, 200}, SliceInterpolation::Nearest, 3, 1);
        QCOMPARE(int(grey[0]), 0);
        QCOMPARE(int(grey[1]), 128);
        QCOMPARE(int(grey[2]), 255);
        const std::vector<uint8_t> outside =
            draw(v, axes, 1, vp, {-800, 200}, SliceInterpolation::Nearest, 3, 1);
        QCOMPARE(int(outside[0]) + int(outside[1]) + int(outside[2]), 0);
    }

    // A slab of thickness 0 (or under half a plane) is the slice itself; a
    // slab of N planes is the maximum, minimum or mean of the N planes drawn
    // one by one, centred on the slice and cut at the volume's ends.
    void aSlabIsTheReductionOfItsPlanes_data() {
        QTest::addColumn<Blend>("mode");
        QTest::addColumn<SliceInterpolation>("interpolation");
        QTest::addColumn<int>("orientation");
        for (Blend mode : {Blend::Mip, Blend::MinIp, Blend::Average})
            for (auto [interpolation, name] : {std::pair{SliceInterpolation::Linear, "linear"},
                                                 std::pair{SliceInterpolation::Nearest, "nearest"}})
                for (int o : {0, 2})
                    QTest::newRow(qPrintable(QString("%1 %2 %3").arg(blendName(mode), name).arg(o)))
                        << mode << interpolation << o;
    }
    void aSlabIsTheReductionOfItsPlanes() {
        QFETCH(Blend, mode);
        QFETCH(SliceInterpolation, interpolation);
        QFETCH(int, orientation);
        const Volume v = test::noisyVolume({23, 19, 17}, {0.8, 0.9, 2.0}, 12345);
        const SliceAxes axes = sliceAxes(v.direction, AllSliceOrientations[orientation]);
        const int w = 41, h = 37;
        const SliceViewport vp = fitSlice(v.geometry(), axes, w, h);
        const WindowLevel window{500, 2000}; // no pixel clamps: the mean is seen as it is
        const int64_t slice = 3;
        const std::vector<uint8_t> thin = draw(v, axes, slice, vp, window, interpolation, w, h);
        QCOMPARE(draw(v, axes, slice, vp, window, interpolation, w, h, {0, mode}), thin);
        const double spacing = v.spacing[axes.normal];
        QCOMPARE(draw(v, axes, slice, vp, window, interpolation, w, h, {0.4 * spacing, mode}), thin);
        for (int planes : {2, 5, 9}) { // 9 runs past plane 0: the slab is cut there
            const SliceSlab slab{planes * spacing, mode};
            QCOMPARE(slabPlanes(v.geometry(), axes, slab.thicknessMm), int64_t(planes));
            const std::vector<uint8_t> got = draw(v, axes, slice, vp, window, interpolation, w, h, slab);
            const int64_t first = std::max<int64_t>(slice - (planes - 1) / 2, 0), last = slice + planes / 2;
            std::vector<std::vector<uint8_t>> each;
            for (int64_t p = first; p <= last; ++p)
                each.push_back(draw(v, axes, p, vp, window, interpolation, w, h));
            int differs = 0;
            for (size_t i = 0; i < got.size(); ++i) {
                int lo = 255, hi = 0;
                double sum = 0;
                for (const auto& plane : each) {
                    lo = std::min(lo, int(plane[i]));
                    hi = std::max(hi, int(plane[i]));
                    sum += plane[i];
                }
                // The window ramp is monotone, so the extreme of the greys is
                // the grey of the extreme; the mean is taken before rounding.
                if (mode == Blend::Mip)
                    QCOMPARE(int(got[i]), hi);
                else if (mode == Blend::MinIp)
                    QCOMPARE(int(got[i]), lo);
                else
                    QVERIFY2(std::abs(got[i] - sum / double(each.size())) <= 1.0,
                             qPrintable(QString("pixel %1: %2, mean %3").arg(i).arg(got[i]).arg(sum / double(each.size()))));
                differs += got[i] != thin[i];
            }
            QVERIFY2(differs > 200, qPrintable(QString::number(differs))); // the planes really differ
        }
    }

    void scaleBars() {
        QCOMPARE(scaleBarMm(37), 20.0);
        QCOMPARE(scaleBarMm(7), 5.0);
        QCOMPARE(scaleBarMm(100), 100.0);
        QCOMPARE(scaleBarMm(0.3), 0.2);
        QCOMPARE(scaleBarLabel(20), std::string("2 cm"));
        QCOMPARE(scaleBarLabel(5), std::string("5 mm"));
        QCOMPARE(scaleBarLabel(0.5), std::string("0.5 mm"));
        QCOMPARE(scaleBarMm(std::nan("")), 0.0);
    }
};

QTEST_APPLESS_MAIN(TestSliceImage)
#include "tst_sliceimage.moc"
