// The full-resolution cache: what it holds, what a moved ROI still lacks,
// and composition over the context.
#include "FullResolutionCache.h"

#include <QTest>

#include <vector>

using namespace fovea;

namespace {

std::vector<uint8_t> solid(int w, int h, uint8_t value) { return std::vector<uint8_t>(size_t(w) * size_t(h) * 4, value); }

int64_t area(const std::vector<PixelRect>& rects) {
    int64_t a = 0;
    for (const PixelRect& r : rects)
        a += r.area();
    return a;
}

} // namespace

class TestFullResolutionCache : public QObject {
    Q_OBJECT
  private slots:
    void anEmptyCacheLacksTheWholeRoi() {
        FullResolutionCache c;
        c.reset(100, 80);
        const auto missing = c.missing({10, 20, 30, 15});
        QCOMPARE(missing.size(), size_t(1));
        QCOMPARE(missing.front(), (PixelRect{10, 20, 30, 15}));
    }

    void aRoiOutsideTheViewIsClipped() {
        FullResolutionCache c;
        c.reset(100, 80);
        QCOMPARE(area(c.missing({90, 70, 30, 30})), int64_t(10 * 10));
        QVERIFY(c.missing({200, 0, 10, 10}).empty());
        QVERIFY(c.missing({-50, -50, 10, 10}).empty());
    }

    void aRoiMovedSidewaysLacksOnlyTheNewStrip() {
        FullResolutionCache c;
        c.reset(100, 80);
        const auto pixels = solid(100, 80, 7);
        c.store(pixels.data(), 400, {10, 10, 40, 30});
        const auto missing = c.missing({20, 10, 40, 30});
        QCOMPARE(missing.size(), size_t(1));
        QCOMPARE(missing.front(), (PixelRect{50, 10, 10, 30}));
        // Diagonally: an L-shape, two rectangles, exactly the new pixels.
        const auto diagonal = c.missing({20, 20, 40, 30});
        QCOMPARE(area(diagonal), int64_t(40 * 30 - 30 * 20));
        QVERIFY(diagonal.size() <= 3);
        // Back over what is held: nothing to do.
        QVERIFY(c.missing({15, 15, 20, 20}).empty());
        QCOMPARE(c.heldPixels(), int64_t(40 * 30));
    }

    void storingTwiceCountsOnce() {
        FullResolutionCache c;
        c.reset(50, 50);
        const auto pixels = solid(50, 50, 1);
        c.store(pixels.data(), 200, {0, 0, 20, 20});
        c.store(pixels.data(), 200, {10, 10, 20, 20});
        QCOMPARE(c.heldPixels(), int64_t(400 + 400 - 100));
        c.forget({0, 0, 10, 10});
        QCOMPARE(c.heldPixels(), int64_t(700 - 100));
        QVERIFY(!c.holds(5, 5) && c.holds(15, 15));
    }

    void drawOverKeepsTheContextWhereNothingIsHeld() {
        FullResolutionCache c;
        c.reset(8, 4);
        auto pixels = solid(8, 4, 0);
        for (size_t i = 0; i < pixels.size(); ++i)
            pixels[i] = uint8_t(i % 251);
        c.store(pixels.data(), 32, {2, 1, 3, 2});
        QImage frame(8, 4, QImage::Format_RGBA8888);
        frame.fill(QColor(9, 9, 9));
        const QImage context = frame.copy();
        c.drawOver(frame);
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 8; ++x) {
                const bool held = x >= 2 && x < 5 && y >= 1 && y < 3;
                const uchar* got = frame.constScanLine(y) + x * 4;
                const uchar* want = held ? &pixels[size_t(y * 32 + x * 4)] : context.constScanLine(y) + x * 4;
                QVERIFY(std::equal(got, got + 4, want));
            }
        const PixelRect clip{0, 0, 3, 4};
        QImage clipped = context.copy();
        c.drawOver(clipped, &clip);
        QCOMPARE(clipped.pixel(3, 1), context.pixel(3, 1)); // held but outside the clip
        QVERIFY(clipped.pixel(2, 1) != context.pixel(2, 1));
        QCOMPARE(c.heldMask().pixelColor(2, 1).red(), 255);
        QCOMPARE(c.heldMask().pixelColor(0, 0).red(), 0);
    }
};

QTEST_APPLESS_MAIN(TestFullResolutionCache)
#include "tst_fullresolutioncache.moc"
