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
        for (const char* name : {"fpsLabel", "contextMsLabel", "roiMsLabel", "roiPercentLabel", "frameTimePlot"}) {
            QWidget* w = dock.findChild<QWidget*>(name);
            QVERIFY2(w, name);
            QCOMPARE(w->accessibleName(), QString(name));
        }
        QVERIFY(dock.findChild<FrameTimePlot*>("frameTimePlot"));
        for (const char* name : {"fpsLabel", "contextMsLabel", "roiMsLabel", "roiPercentLabel"})
            QCOMPARE(labelText(dock, name), QString("—"));
    }

    void showsTheLastFrame() {
        PerformanceDock dock;
        dock.addFrame(10, 15, 0.25);
        QCOMPARE(labelText(dock, "contextMsLabel"), QString("10.0 ms"));
        QCOMPARE(labelText(dock, "roiMsLabel"), QString("15.0 ms"));
        QCOMPARE(labelText(dock, "roiPercentLabel"), QString("25.0 %"));
        QCOMPARE(labelText(dock, "fpsLabel"), QString("40.0 fps"));
    }

    void aMissingPassShowsADash() {
        PerformanceDock dock;
        dock.addFrame(NaN, 20, 1.0); // CPU only: no context pass
        QCOMPARE(labelText(dock, "contextMsLabel"), QString("—"));
        QCOMPARE(labelText(dock, "roiMsLabel"), QString("20.0 ms"));
        QCOMPARE(labelText(dock, "fpsLabel"), QString("50.0 fps"));
        dock.addFrame(8, NaN, NaN); // GPU only: no ROI
        QCOMPARE(labelText(dock, "contextMsLabel"), QString("8.0 ms"));
        QCOMPARE(labelText(dock, "roiMsLabel"), QString("—"));
        QCOMPARE(labelText(dock, "roiPercentLabel"), QString("—"));
        // Mean over both frames: (20 + 8) / 2 ms.
        QCOMPARE(dock.fps(), 1000.0 / 14.0);
    }

    void fpsIsOverTheLastFramesOnly() {
        PerformanceDock dock;
        QVERIFY(std::isnan(dock.fps()));
        for (int i = 0; i < 5; ++i)
            dock.addFrame(100, 0, 0);
        QCOMPARE(dock.fps(), 10.0);
        for (int i = 0; i < PerformanceDock::FpsWindow; ++i)
            dock.addFrame(2, 3, 0.1);
        QCOMPARE(dock.fps(), 200.0);
        QCOMPARE(labelText(dock, "fpsLabel"), QString("200.0 fps"));
    }

    void framesWithoutTimeGiveNoRate() {
        PerformanceDock dock;
        dock.addFrame(NaN, NaN, NaN);
        QVERIFY(std::isnan(dock.fps()));
        QCOMPARE(labelText(dock, "fpsLabel"), QString("—"));
        dock.addFrame(std::numeric_limits<double>::infinity(), -5, 2.0);
        QCOMPARE(labelText(dock, "contextMsLabel"), QString("—"));
    }

    void clearForgetsEverything() {
        PerformanceDock dock;
        dock.addFrame(10, 10, 0.5);
        dock.clear();
        QVERIFY(std::isnan(dock.fps()));
        QCOMPARE(dock.plot()->frameCount(), 0);
        for (const char* name : {"fpsLabel", "contextMsLabel", "roiMsLabel", "roiPercentLabel"})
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
