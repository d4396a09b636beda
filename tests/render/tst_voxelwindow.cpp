// The CPU pass on a window of a volume (what an out-of-core volume brings
// into memory): the footprint of a view rectangle holds every voxel its rays
// read, so a render from exactly that box gives the in-memory bytes.
#include "CpuRayCaster.h"
#include "Phantom.h"
#include "RayFootprint.h"
#include "RenderCheck.h"

#include <QTest>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <vector>

using namespace fovea;
using fovea::test::rotation;

namespace {

// The box's voxels in a heap block of exactly their size, so that a read
// outside it is a sanitizer error in the dev build.
std::unique_ptr<int16_t[]> copyBox(const Volume& v, const IndexBox& box) {
    auto out = std::make_unique<int16_t[]>(size_t(box.voxelCount()));
    int16_t* p = out.get();
    for (int64_t z = box.lo[2]; z <= box.hi[2]; ++z)
        for (int64_t y = box.lo[1]; y <= box.hi[1]; ++y)
            for (int64_t x = box.lo[0]; x <= box.hi[0]; ++x)
                *p++ = v.at(x, y, z);
    return out;
}

struct View {
    const char* name;
    Camera camera;
    PixelRect roi;
};

// Oblique, parallel, head-on and from inside, on a phantom with anisotropic
// spacing and a rotated direction matrix.
Volume skewedPhantom() {
    Volume v = makePhantom(PhantomSize::Tiny);
    v.spacing = {v.spacing.x, 0.8 * v.spacing.y, 1.3 * v.spacing.z};
    v.direction = rotation({1, 2, 3}, 25);
    return v;
}

std::vector<View> views(const Volume& v) {
    std::vector<View> out;
    out.push_back({"oblique", test::phantomCamera(v, 30, 20, 1.5), {20, 12, 8, 6}});
    Camera parallel = test::phantomCamera(v, -50, 35, 1.5);
    parallel.parallel = true;
    parallel.parallelScale = 40;
    out.push_back({"parallel", parallel, {30, 20, 17, 9}});
    out.push_back({"head-on", test::phantomCamera(v, 0, 0, 1.5), {27, 17, 5, 5}});
    Camera inside = test::phantomCamera(v, 10, 5, 1.5);
    double b[6];
    v.bounds(b);
    const Vec3 centre{0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])};
    inside.focalPoint = centre + (centre - inside.position);
    inside.position = centre;
    out.push_back({"inside", inside, {10, 5, 6, 5}});
    return out;
}

RayCastSettings variant(int which) {
    RayCastSettings s;
    s.sampleDistance = 0.9;
    switch (which) {
    case 1:
        s.raysPerPixel = 4;
        s.stepFactor = 2;
        break;
    case 2:
        s.shading.enabled = true;
        s.shading.gradientOpacity = {{0, 0.2}, {40, 1}};
        break;
    case 3:
        s.classification = Classification::Preintegrated;
        s.shading.enabled = true;
        break;
    case 4:
        s.kernel = MarchKernel::Scalar; // the scalar kernel: its reads are the sanitizer's to check
        s.shading.enabled = true;
        break;
    default:
        break;
    }
    return s;
}

} // namespace

class TestVoxelWindow : public QObject {
    Q_OBJECT
  private slots:
    void aRenderFromTheFootprintIsTheInMemoryRender_data() {
        QTest::addColumn<int>("view");
        QTest::addColumn<int>("settings");
        const char* names[] = {"plain", "4 rays step/2", "shaded, gradient opacity",
                               "pre-integrated shaded", "scalar shaded"};
        for (int view = 0; view < 4; ++view)
            for (int s = 0; s < 5; ++s)
                QTest::addRow("view %d, %s", view, names[s]) << view << s;
    }
    void aRenderFromTheFootprintIsTheInMemoryRender() {
        QFETCH(int, view);
        QFETCH(int, settings);
        const Volume v = skewedPhantom();
        const MinMaxBlocks blocks(v);
        const PreparedTransferFunction tf(TransferFunction::fromWindowLevel({50, 350}), v, blocks);
        const View at = views(v)[size_t(view)];
        const RayCastSettings s = variant(settings);
        const int w = 60, h = 40;
        std::vector<uint8_t> whole(size_t(w * h * 4), 0), windowed(size_t(w * h * 4), 0);
        CpuRayCaster(v, blocks).render(at.camera, w, h, {0, 0, w, h}, tf, s, whole.data(), w * 4);

        const IndexBox box = rayFootprint(at.camera, w, h, at.roi, v.geometry());
        QVERIFY(!box.empty());
        QVERIFY2(box.voxelCount() < v.voxelCount(), at.name); // a real window, not the volume
        const auto voxels = copyBox(v, box);
        CpuRayCaster(v.geometry(), {voxels.get(), box}, blocks)
            .render(at.camera, w, h, at.roi, tf, s, windowed.data(), w * 4);
        for (int y = at.roi.y; y < at.roi.y + at.roi.height; ++y)
            for (int x = at.roi.x; x < at.roi.x + at.roi.width; ++x)
                for (int ch = 0; ch < 4; ++ch)
                    QCOMPARE(windowed[size_t((y * w + x) * 4 + ch)],
                             whole[size_t((y * w + x) * 4 + ch)]);
    }

    // A window one voxel short of the footprint on any side is refused
    // before a ray reads from it.
    void aWindowShortOfTheFootprintIsRefused() {
        const Volume v = skewedPhantom();
        const MinMaxBlocks blocks(v);
        const PreparedTransferFunction tf(TransferFunction::fromWindowLevel({50, 350}), v, blocks);
        const View at = views(v)[0];
        const int w = 60, h = 40;
        const IndexBox box = rayFootprint(at.camera, w, h, at.roi, v.geometry());
        std::vector<uint8_t> rgba(size_t(w * h * 4), 0);
        int refused = 0;
        for (int a = 0; a < 3; ++a)
            for (int side = 0; side < 2; ++side) {
                IndexBox shorter = box;
                const bool atVolumeFace = side == 0 ? box.lo[a] == 0 : box.hi[a] == v.dims()[a] - 1;
                if (atVolumeFace)
                    continue; // cannot be shorter on that side and still be the same volume face
                (side == 0 ? shorter.lo[a] : shorter.hi[a]) += side == 0 ? 1 : -1;
                const auto voxels = copyBox(v, shorter);
                const CpuRayCaster caster(v.geometry(), {voxels.get(), shorter}, blocks);
                QVERIFY_THROWS_EXCEPTION(
                    std::invalid_argument,
                    caster.render(at.camera, w, h, at.roi, tf, {}, rgba.data(), w * 4));
                ++refused;
            }
        QVERIFY(refused >= 2);
    }

    // Picking reads the voxels of its pixel's footprint: from that window it
    // finds what the in-memory volume gives, from another it is refused.
    void pickReadsItsPixelsFootprint() {
        const Volume v = skewedPhantom();
        const MinMaxBlocks blocks(v);
        const TransferFunction bone({{150, 0}, {400, 0.6}, {1000, 0.9}},
                                    {{150, {0.8, 0.3, 0.2}}, {1000, {1, 1, 0.9}}});
        const PreparedTransferFunction tf(bone, v, blocks);
        const Camera c = test::phantomCamera(v, 30, 20, 1.5);
        const int w = 60, h = 40;
        int hits = 0;
        for (int y = 2; y < h; y += 4)
            for (int x = 2; x < w; x += 4) {
                const std::optional<PickedSample> expected =
                    CpuRayCaster(v, blocks).pick(c, w, h, x + 0.5, y + 0.5, tf, {});
                const IndexBox box = rayFootprint(c, w, h, {x, y, 1, 1}, v.geometry());
                if (box.empty()) {
                    QVERIFY(!expected);
                    continue;
                }
                const auto voxels = copyBox(v, box);
                const std::optional<PickedSample> got =
                    CpuRayCaster(v.geometry(), {voxels.get(), box}, blocks)
                        .pick(c, w, h, x + 0.5, y + 0.5, tf, {});
                QCOMPARE(bool(got), bool(expected));
                if (got) {
                    QCOMPARE(got->t, expected->t);
                    ++hits;
                }
            }
        QVERIFY2(hits >= 5, qPrintable(QString::number(hits)));
        const Volume upright = makePhantom(PhantomSize::Tiny);
        const MinMaxBlocks uprightBlocks(upright);
        const PreparedTransferFunction uprightTf(bone, upright, uprightBlocks);
        const Camera front = test::phantomCamera(upright, 0, 0, 1.5);
        const IndexBox elsewhere = rayFootprint(front, w, h, {18, 10, 2, 2}, upright.geometry());
        const IndexBox picked = rayFootprint(front, w, h, {40, 28, 1, 1}, upright.geometry());
        QVERIFY(!elsewhere.empty() && !picked.empty() && !elsewhere.contains(picked));
        const auto voxels = copyBox(upright, elsewhere);
        QVERIFY_THROWS_EXCEPTION(
            std::invalid_argument,
            (void)CpuRayCaster(upright.geometry(), {voxels.get(), elsewhere}, uprightBlocks)
                .pick(front, w, h, 40.5, 28.5, uprightTf, {}));
    }

    void footprints() {
        const Volume v = makePhantom(PhantomSize::Tiny);
        const Camera c = test::phantomCamera(v, 0, 0, 1.5);
        const int w = 60, h = 40;
        // The whole view of a reset camera sees the whole volume.
        QCOMPARE(rayFootprint(c, w, h, {0, 0, w, h}, v.geometry()), IndexBox::whole(v.dims()));
        // A view rectangle beside the volume reads nothing.
        Camera away = c;
        away.focalPoint = away.focalPoint + 10.0 * (away.focalPoint - away.position);
        away.position = away.position + Vec3{1000, 0, 0};
        QVERIFY(rayFootprint(away, w, h, {0, 0, 4, 4}, v.geometry()).empty());
        // A smaller rectangle of the same view reads fewer voxels.
        const IndexBox big = rayFootprint(c, w, h, {10, 10, 30, 20}, v.geometry());
        const IndexBox small = rayFootprint(c, w, h, {20, 15, 10, 10}, v.geometry());
        QVERIFY(big.contains(small));
        QVERIFY(small.voxelCount() < big.voxelCount());
    }
};

QTEST_APPLESS_MAIN(TestVoxelWindow)
#include "tst_voxelwindow.moc"
