// The performance dock and its frame-time plot: labels, "—" for a pass a
// mode does not have, the frame rate, and a plot that paints what it holds.
#include "FrameTimePlot.h"
#include "PerformanceDock.h"

#include <QApplication>
#include <QLabel>
#include <QTest>

#include <cmath>
#include <limits>

using namespace fovea;

namespace {

constexpr double NaN = std::numeric_limits<double>::quiet_NaN();

QString labelText(QWidget& dock, const char* name) {
    auto* label = dock.findChild<QLabel*>(name);
    return label ? label->text() : QString("<no %1>").arg(name);
}

// Whether `c` is close to the reference colour (the plot paints solid bars).
bool near(QColor c, QColor reference) {
    return std::abs(c.red() - reference.red()) < 8 && std::abs(c.green() - reference.green()) < 8 &&
           std::abs(c.blue() - reference.blue()) < 8;
}

} // namespace

class TestPerformanceDock : public QObject {
    Q_OBJECT

  private slots:
    void everyPartHasItsNameTwice() {
        PerformanceDock dock;
        QCOMPARE(dock.accessibleName(), QString("performanceDock"));
        QCOMPARE(dock.objectName(), QString("performanceDock"));
        for (const char* name :
             {"fpsLabel", "frameMsLabel", "contextMsLabel", "roiMsLabel", "roiPercentLabel", "frameTimePlot"}) {
            QWidget* w = dock.findChild<QWidget*>(name);
            QVERIFY2(w, name);
            QCOMPARE(w->accessibleName(), QString(name));
        }
        QVERIFY(dock.findChild<FrameTimePlot*>("frameTimePlot"));
        for (const char* name : {"frameMsLabel", "contextMsLabel", "roiMsLabel", "roiPercentLabel"})
            QCOMPARE(labelText(dock, name), QString("—"));
        QCOMPARE(labelText(dock, "fpsLabel"), QString("idle"));
    }

    // The passes' times and their mean, never a rate: a frame rendered is
    // not a frame shown.
    void showsTheLastFrame() {
        PerformanceDock dock;
        dock.addFrame(10, 15, 0.25);
        QCOMPARE(labelText(dock, "contextMsLabel"), QString("10.0 ms"));
        QCOMPARE(labelText(dock, "roiMsLabel"), QString("15.0 ms"));
        QCOMPARE(labelText(dock, "roiPercentLabel"), QString("25.0 %"));
        QCOMPARE(labelText(dock, "frameMsLabel"), QString("25.0 ms"));
        QCOMPARE(labelText(dock, "fpsLabel"), QString("idle"));
    }

    void aMissingPassShowsADash() {
        PerformanceDock dock;
        dock.addFrame(NaN, 20, 1.0); // CPU only: no context pass
        QCOMPARE(labelText(dock, "contextMsLabel"), QString("—"));
        QCOMPARE(labelText(dock, "roiMsLabel"), QString("20.0 ms"));
        dock.addFrame(8, NaN, NaN); // GPU only: no ROI
        QCOMPARE(labelText(dock, "contextMsLabel"), QString("8.0 ms"));
        QCOMPARE(labelText(dock, "roiMsLabel"), QString("—"));
        QCOMPARE(labelText(dock, "roiPercentLabel"), QString("—"));
        QCOMPARE(dock.meanFrameMs(), 14.0); // (20 + 8) / 2
    }

    void theFrameTimeIsOverTheLastFramesOnly() {
        PerformanceDock dock;
        QVERIFY(std::isnan(dock.meanFrameMs()));
        for (int i = 0; i < 5; ++i)
            dock.addFrame(100, 0, 0);
        QCOMPARE(dock.meanFrameMs(), 100.0);
        for (int i = 0; i < PerformanceDock::FrameTimeWindow; ++i)
            dock.addFrame(2, 3, 0.1);
        QCOMPARE(dock.meanFrameMs(), 5.0);
    }

    // The display rate: frames painted in the last second, on the dock's
    // clock; none is "idle".
    void theRateCountsTheFramesPaintedInTheLastSecond() {
        PerformanceDock dock;
        for (qint64 at = 10'000; at < 12'000; at += 40) // 25 a second for two seconds
            dock.framePainted(at);
        QCOMPARE(dock.displayRate(11'990), 25.0);
        dock.showRateAt(11'990);
        QCOMPARE(labelText(dock, "fpsLabel"), QString("25 fps"));
        QCOMPARE(dock.displayRate(12'500), 12.0); // 11 520 .. 11 960 ms still in the window
        dock.showRateAt(13'000);
        QCOMPARE(labelText(dock, "fpsLabel"), QString("idle"));
        QCOMPARE(dock.displayRate(13'000), 0.0);
    }

    void framesWithoutTimeGiveNoFrameTime() {
        PerformanceDock dock;
        dock.addFrame(NaN, NaN, NaN);
        QVERIFY(std::isnan(dock.meanFrameMs()));
        QCOMPARE(labelText(dock, "frameMsLabel"), QString("—"));
        dock.addFrame(std::numeric_limits<double>::infinity(), -5, 2.0);
        QCOMPARE(labelText(dock, "contextMsLabel"), QString("—"));
    }

    void clearForgetsEverything() {
        PerformanceDock dock;
        dock.addFrame(10, 10, 0.5);
        dock.framePainted(dock.nowMs());
        dock.clear();
        QVERIFY(std::isnan(dock.meanFrameMs()));
        QCOMPARE(dock.displayRate(dock.nowMs()), 0.0);
        QCOMPARE(dock.plot()->frameCount(), 0);
        for (const char* name : {"frameMsLabel", "contextMsLabel", "roiMsLabel", "roiPercentLabel"})
            QCOMPARE(labelText(dock, name), QString("—"));
    }

    void plotKeepsTheLastFramesAndAScaleThatFits() {
        FrameTimePlot plot;
        QCOMPARE(plot.scaleMs(), 1.0);
        for (int i = 0; i < 200; ++i)
            plot.addFrame(i < 50 ? 300 : 4, 3);
        QCOMPARE(plot.frameCount(), FrameTimePlot::Capacity);
        QCOMPARE(plot.scaleMs(), 10.0); // the 300 ms frames have scrolled out: 7 ms -> 10
        plot.setTargetFps(30);          // 33.3 ms
        QCOMPARE(plot.scaleMs(), 50.0);
        plot.setTargetFps(NaN);
        QCOMPARE(plot.targetFps(), 0.0);
        plot.clear();
        QCOMPARE(plot.frameCount(), 0);
    }

    void plotPaintsStackedBars() {
        FrameTimePlot plot;
        plot.resize(240, 100);
        plot.addFrame(NaN, NaN);
        plot.addFrame(std::numeric_limits<double>::infinity(), -1);
        plot.addFrame(50, 50); // fills the plot: scale 100 ms
        plot.setTargetFps(5);  // 200 ms: the scale grows to hold the line
        plot.setTargetFps(0);
        const QImage image = plot.grab().toImage();
        QVERIFY(!image.isNull());
        const int x = image.width() - 2; // inside the newest bar
        QVERIFY2(near(image.pixelColor(x, image.height() - 10), QColor(70, 130, 200)), "context at the bottom");
        QVERIFY2(near(image.pixelColor(x, 10), QColor(235, 150, 50)), "ROI on top");
    }

    void dockShowsInAWindow() {
        PerformanceDock dock;
        dock.setTargetFps(20);
        for (int i = 0; i < 150; ++i)
            dock.addFrame(i % 3 ? 12.0 : NaN, i % 5 ? 30.0 : NaN, 0.3);
        dock.show();
        QVERIFY(QTest::qWaitForWindowExposed(&dock));
        QVERIFY(!dock.grab().isNull());
    }
};

QTEST_MAIN(TestPerformanceDock)
#include "tst_performancedock.moc"
