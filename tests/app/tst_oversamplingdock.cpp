// The oversampling dock: the choices, the signal, setters that do not
// emit, and the measured cost against one ray per pixel.
#include "OversamplingDock.h"

#include <QApplication>
#include <QComboBox>
#include <QLabel>
#include <QSignalSpy>
#include <QSpinBox>
#include <QTest>

#include <limits>

using namespace fovea;

namespace {

template <typename W> W* child(QWidget& dock, const char* name) {
    W* w = dock.findChild<W*>(name);
    if (!w)
        qFatal("no %s in the dock", name);
    return w;
}

QString costText(OversamplingDock& dock) { return child<QLabel>(dock, "oversamplingCostLabel")->text(); }

} // namespace

class TestOversamplingDock : public QObject {
    Q_OBJECT

  private slots:
    void everyPartHasItsNameTwice() {
        OversamplingDock dock;
        QCOMPARE(dock.objectName(), QString("oversamplingDock"));
        QCOMPARE(dock.accessibleName(), QString("oversamplingDock"));
        for (const char* name : {"raysPerPixelCombo", "stepFactorSpinBox", "oversamplingCostLabel"}) {
            QWidget* w = dock.findChild<QWidget*>(name);
            QVERIFY2(w, name);
            QCOMPARE(w->accessibleName(), QString(name));
        }
    }

    void offersTheDesignsChoices() {
        OversamplingDock dock;
        auto* rays = child<QComboBox>(dock, "raysPerPixelCombo");
        QCOMPARE(rays->count(), 4);
        const int expected[] = {1, 4, 16, 64};
        for (int i = 0; i < 4; ++i) {
            QCOMPARE(rays->itemData(i).toInt(), expected[i]);
            QCOMPARE(rays->itemText(i), QString::number(expected[i]));
        }
        auto* step = child<QSpinBox>(dock, "stepFactorSpinBox");
        QCOMPARE(step->minimum(), 1);
        QCOMPARE(step->maximum(), 8);
        QCOMPARE(dock.raysPerPixel(), 1);
        QCOMPARE(dock.stepFactor(), 1);
        QCOMPARE(costText(dock), QString("—"));
    }

    void userChangesEmit() {
        OversamplingDock dock;
        QSignalSpy spy(&dock, &OversamplingDock::oversamplingChanged);
        child<QComboBox>(dock, "raysPerPixelCombo")->setCurrentIndex(2);
        QCOMPARE(spy.size(), 1);
        QCOMPARE(spy[0][0].toInt(), 16);
        QCOMPARE(spy[0][1].toInt(), 1);
        child<QSpinBox>(dock, "stepFactorSpinBox")->setValue(3);
        QCOMPARE(spy.size(), 2);
        QCOMPARE(spy[1][0].toInt(), 16);
        QCOMPARE(spy[1][1].toInt(), 3);
    }

    void settersDoNotEmitAndSnap() {
        OversamplingDock dock;
        QSignalSpy spy(&dock, &OversamplingDock::oversamplingChanged);
        dock.setOversampling(64, 4);
        QCOMPARE(dock.raysPerPixel(), 64);
        QCOMPARE(dock.stepFactor(), 4);
        dock.setOversampling(5, 20); // not offered: nearest, clamped
        QCOMPARE(dock.raysPerPixel(), 4);
        QCOMPARE(dock.stepFactor(), 8);
        dock.setOversampling(0, 0);
        QCOMPARE(dock.raysPerPixel(), 1);
        QCOMPARE(dock.stepFactor(), 1);
        QCOMPARE(spy.size(), 0);
    }

    void showsTheCostAgainstOneRay() {
        OversamplingDock dock;
        dock.setMeasuredCost(42, 11);
        QCOMPARE(costText(dock), QString("ROI pass 42 ms (×3.8 vs 1 ray)"));
        dock.setMeasuredCost(4.2, std::numeric_limits<double>::quiet_NaN());
        QCOMPARE(costText(dock), QString("ROI pass 4.2 ms"));
    }

    void measurementsCompareCostPerRoiArea() {
        OversamplingDock dock;
        dock.addMeasurement(4, 1, 42, 0.25);
        QCOMPARE(costText(dock), QString("ROI pass 42 ms")); // no 1-ray frame yet
        dock.addMeasurement(1, 1, 11, 0.25);
        QCOMPARE(costText(dock), QString("ROI pass 11 ms (×1.0 vs 1 ray)"));
        // Twice the area at 4 rays: twice the ms, the same ratio.
        dock.addMeasurement(4, 1, 84, 0.5);
        QCOMPARE(costText(dock), QString("ROI pass 84 ms (×3.8 vs 1 ray)"));
        // One slow baseline frame among several does not move the ratio.
        for (double ms : {11.0, 11.0, 30.0})
            dock.addMeasurement(1, 1, ms, 0.25);
        dock.addMeasurement(4, 1, 42, 0.25);
        QCOMPARE(costText(dock), QString("ROI pass 42 ms (×3.8 vs 1 ray)"));
        // Figures that mean nothing are ignored.
        dock.addMeasurement(4, 1, -1, 0.25);
        dock.addMeasurement(4, 1, std::numeric_limits<double>::infinity(), 0.25);
        QCOMPARE(costText(dock), QString("ROI pass 42 ms (×3.8 vs 1 ray)"));
        dock.clearMeasurements();
        QCOMPARE(costText(dock), QString("—"));
        dock.addMeasurement(16, 2, 50, 0.1);
        QCOMPARE(costText(dock), QString("ROI pass 50 ms"));
    }
};

QTEST_MAIN(TestOversamplingDock)
#include "tst_oversamplingdock.moc"
