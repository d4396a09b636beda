// The frame planner without a GL context: every scene field moves a
// staleness key, each key clears what it must and nothing more, the CPU is
// asked only for missing pixels, refinement tiles come nearest the ROI first
// and end on the CPU-only frame, and the TF table cache keeps the last two.
#include "CpuSceneRenderer.h"
#include "FramePlanner.h"
#include "Phantom.h"
#include "TransferFunctionCache.h"

#include <QTest>

#include <functional>

using namespace fovea;

class TestFramePlanner : public QObject {
    Q_OBJECT
    std::shared_ptr<const Volume> m_volume = std::make_shared<const Volume>(makePhantom(PhantomSize::Tiny));

    Scene hybrid() const {
        Scene s;
        s.mode = RenderMode::Hybrid;
        s.viewportWidth = 200;
        s.viewportHeight = 150;
        s.roi = PixelRect{60, 40, 50, 40};
        s.camera = defaultCamera(s, *m_volume);
        return s;
    }

    // Renders a piece of work as the controller's pool job does.
    void run(FramePlanner& planner, TransferFunctionCache& tables, const CpuWork& work) const {
        const Scene& s = *planner.shown();
        std::vector<uint8_t> rgba(size_t(s.viewportWidth) * size_t(s.viewportHeight) * 4);
        const CpuRayCaster caster(*m_volume, tables.blocks());
        const PreparedTransferFunction& tf = tables.prepare(work.lens ? *s.lensTf : s.tf);
        for (const PixelRect& r : work.rects)
            caster.render(sceneCamera(s, *m_volume), s.viewportWidth, s.viewportHeight, r, tf, work.settings,
                          rgba.data(), int64_t(s.viewportWidth) * 4);
        planner.store(work, rgba.data(), int64_t(s.viewportWidth) * 4);
    }

  private slots:
    void everySceneFieldMovesAKey_data() {
        QTest::addColumn<int>("field");
        // Scene's 23 fields, in its order (FrameKeys::of names them all).
        const char* fields[] = {"volume", "series", "viewportWidth", "viewportHeight", "camera", "tf", "shading",
                                "lensTf", "lensShading", "classification", "blend", "lensBlend", "cuts", "roi", "raysPerPixel", "stepFactor",
                                "rayJitter", "mode", "sampleDistance", "opacityUnitDistance", "vramBudgetMiB",
                                "memoryBudgetMiB", "background"};
        for (int i = 0; i < int(std::size(fields)); ++i)
            QTest::newRow(fields[i]) << i;
    }
    void everySceneFieldMovesAKey() {
        QFETCH(int, field);
        const Scene a = hybrid();
        Scene b = a;
        const std::function<void(Scene&)> change[] = {
            [](Scene& s) { s.volume = "phantom:small"; },
            [](Scene& s) { s.series = "1.2.3:2"; },
            [](Scene& s) { s.viewportWidth += 1; },
            [](Scene& s) { s.viewportHeight += 1; },
            [](Scene& s) { azimuth(*s.camera, 1); },
            [](Scene& s) { s.tf = TransferFunction::fromWindowLevel({10, 100}); },
            [](Scene& s) { s.shading.enabled = true; },
            [](Scene& s) { s.lensTf = TransferFunction::fromWindowLevel({10, 100}); },
            [](Scene& s) { s.lensShading = Shading{}; },
            [](Scene& s) { s.classification = Classification::Preintegrated; },
            [](Scene& s) { s.blend = Blend::Mip; },
            [](Scene& s) { s.lensBlend = Blend::MinIp; },
            [](Scene& s) { s.cuts.clipPlanes.push_back({{0, 0, 0}, {1, 0, 0}}); },
            [](Scene& s) { s.roi->x += 1; },
            [](Scene& s) { s.raysPerPixel = 4; },
            [](Scene& s) { s.stepFactor = 2; },
            [](Scene& s) { s.rayJitter = !s.rayJitter; },
            [](Scene& s) { s.mode = RenderMode::Gpu; },
            [](Scene& s) { s.sampleDistance = 0.7; },
            [](Scene& s) { s.opacityUnitDistance = 2; },
            [](Scene& s) { s.vramBudgetMiB = 64; },
            [](Scene& s) { s.memoryBudgetMiB = 512; },
            [](Scene& s) { s.background = {0.1, 0.2, 0.3}; },
        };
        static_assert(std::size(change) == 23);
        change[field](b);
        QVERIFY(!(a == b));
        // Where the voxels live changes no pixel: the memory budget is the one field that moves no key.
        const bool movesAKey = QTest::currentDataTag() != QByteArray("memoryBudgetMiB");
        QCOMPARE(!(FrameKeys::of(a) == FrameKeys::of(b)), movesAKey);
    }

    void eachKeyClearsWhatItMust() {
        const FrameKeys base = FrameKeys::of(hybrid());
        auto stale = [&](const std::function<void(Scene&)>& f) {
            Scene s = hybrid();
            f(s);
            return Staleness::between(base, FrameKeys::of(s));
        };
        const Staleness roi = stale([](Scene& s) { s.roi->x += 5; });
        QVERIFY(roi.roi && !roi.pixels());
        const Staleness rays = stale([](Scene& s) { s.raysPerPixel = 4; });
        QVERIFY(!rays.context && rays.cache && rays.lens);
        const Staleness lens = stale([](Scene& s) { s.lensTf = TransferFunction::fromWindowLevel({0, 10}); });
        QVERIFY(!lens.context && !lens.cache && lens.lens);
        const Staleness lensBlend = stale([](Scene& s) { s.lensBlend = Blend::Mip; });
        QVERIFY(!lensBlend.context && !lensBlend.cache && lensBlend.lens);
        const Staleness blend = stale([](Scene& s) { s.blend = Blend::Average; });
        QVERIFY(blend.context && blend.cache && blend.lens);
        const Staleness crop = stale([](Scene& s) { s.cuts.crop = CropBox{{-10, -10, -10}, {10, 10, 10}}; });
        QVERIFY(crop.context && crop.cache && crop.lens); // both passes and the lens cut alike
        const Staleness shading = stale([](Scene& s) { s.shading.specular = 0.5; });
        QVERIFY(shading.context && shading.cache && shading.lens);
        const Staleness lensShading = stale([](Scene& s) {
            s.lensShading = Shading{};
            s.lensShading->enabled = true;
        });
        QVERIFY(!lensShading.context && !lensShading.cache && lensShading.lens);
        const Staleness camera = stale([](Scene& s) { azimuth(*s.camera, 2); });
        QVERIFY(camera.context && camera.cache && camera.lens);
        QVERIFY(Staleness::between(std::nullopt, base).context);
        QVERIFY(!Staleness::between(base, base).pixels() && !Staleness::between(base, base).roi);
    }

    void theCpuIsAskedOnlyForMissingPixels() {
        FramePlanner planner(m_volume);
        TransferFunctionCache tables(m_volume);
        Scene s = hybrid();
        FramePlan plan = planner.plan(s);
        QVERIFY(plan.contextPass);
        QCOMPARE(plan.cpu.pixels(), int64_t(50) * 40);
        run(planner, tables, plan.cpu);
        plan = planner.plan(s);
        QVERIFY(!plan.contextPass && plan.cpu.rects.empty());
        s.roi->x += 10; // a strip of 10 x 40 is new
        plan = planner.plan(s);
        QCOMPARE(plan.cpu.pixels(), int64_t(10) * 40);
        s.mode = RenderMode::Gpu;
        plan = planner.plan(s);
        QVERIFY(plan.contextPass && plan.cpu.rects.empty() && !plan.waitForCpu);
        s.mode = RenderMode::Cpu;
        plan = planner.plan(s);
        QVERIFY(!plan.contextPass && plan.waitForCpu);
        QCOMPARE(plan.cpu.pixels(), int64_t(200) * 150);
    }

    // Tile after tile, nearest the ROI first, until the view is the CPU-only frame.
    void refinementEndsOnTheCpuOnlyFrame() {
        FramePlanner planner(m_volume);
        TransferFunctionCache tables(m_volume);
        Scene s = hybrid();
        s.raysPerPixel = 4; // the ROI's oversampling applies to refined pixels too
        run(planner, tables, planner.plan(s).cpu);
        const double cx = s.roi->x + s.roi->width / 2.0, cy = s.roi->y + s.roi->height / 2.0;
        double lastDistance = -1;
        int tiles = 0;
        while (std::optional<CpuWork> work = planner.nextRefinement()) {
            QCOMPARE(work->kind, CpuWork::Kind::Refinement);
            const PixelRect first = work->rects.front();
            const int tx = first.x / FramePlanner::TileSize * FramePlanner::TileSize;
            const int ty = first.y / FramePlanner::TileSize * FramePlanner::TileSize;
            const PixelRect tile = clipToView({tx, ty, FramePlanner::TileSize, FramePlanner::TileSize}, 200, 150);
            const double dx = tile.x + tile.width / 2.0 - cx, dy = tile.y + tile.height / 2.0 - cy;
            QVERIFY(dx * dx + dy * dy >= lastDistance);
            lastDistance = dx * dx + dy * dy;
            run(planner, tables, *work);
            QVERIFY(++tiles <= 20);
        }
        QCOMPARE(tiles, 4 * 3);
        QVERIFY(planner.complete());
        Scene cpu = s;
        cpu.mode = RenderMode::Cpu;
        QCOMPARE(planner.compose(), CpuSceneRenderer(m_volume).render(cpu).image);
        s.mode = RenderMode::Gpu;
        planner.plan(s);
        QVERIFY(!planner.nextRefinement()); // only hybrid frames refine
    }

    void theTableCacheKeepsTheLastTwo() {
        TransferFunctionCache tables(m_volume);
        const TransferFunction a = TransferFunction::fromWindowLevel({50, 350});
        const TransferFunction b = TransferFunction::fromWindowLevel({300, 900});
        const TransferFunction c = TransferFunction::fromWindowLevel({0, 100});
        tables.prepare(a);
        tables.prepare(b);
        tables.prepare(a);
        QCOMPARE(tables.tablesBuilt(), 2);
        tables.prepare(c); // b was used longest ago
        tables.prepare(a);
        QCOMPARE(tables.tablesBuilt(), 3);
        tables.prepare(b);
        QCOMPARE(tables.tablesBuilt(), 4);
    }
};

QTEST_GUILESS_MAIN(TestFramePlanner)
#include "tst_frameplanner.moc"
