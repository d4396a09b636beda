// The rendering dock on its own: every control by objectName, setters that
// stay silent, and one signal per thing the user changes.
#include "RenderingDock.h"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QPushButton>
#include <QTableWidget>
#include <QSignalSpy>
#include <QTest>

using namespace fovea;

namespace {

template <typename W> W* child(QWidget& parent, const char* name) {
    W* w = parent.findChild<W*>(name);
    if (!w)
        qWarning("no child named %s", name);
    return w;
}

std::optional<double> optionalArg(const QSignalSpy& spy) { return spy.last().first().value<std::optional<double>>(); }

} // namespace

class TestRenderingDock : public QObject {
    Q_OBJECT

  private slots:
    void everyControlHasItsNameTwice() {
        RenderingDock dock;
        QCOMPARE(dock.objectName(), QString("renderingDock"));
        QCOMPARE(dock.accessibleName(), QString("renderingDock"));
        for (const char* name : {"renderModeCombo", "sampleDistanceSpinBox", "sampleDistanceAutoCheckBox",
                                 "vramBudgetSpinBox", "vramBudgetAutoCheckBox", "contextScaleLabel",
                                 "keepFullResolutionCheckBox", "showFullResolutionOverlayCheckBox", "rayJitterCheckBox"}) {
            QWidget* w = dock.findChild<QWidget*>(name);
            QVERIFY2(w, name);
            QCOMPARE(w->accessibleName(), QString(name));
        }
    }

    void defaultsFollowTheSceneFile() {
        RenderingDock dock;
        const Scene scene;
        QCOMPARE(dock.mode(), scene.mode);
        QCOMPARE(dock.sampleDistance(), scene.sampleDistance);
        QCOMPARE(dock.vramBudgetMiB(), scene.vramBudgetMiB);
        QCOMPARE(dock.rayJitter(), scene.rayJitter);
        QVERIFY(dock.keepFullResolution());
        QVERIFY(!dock.showFullResolutionOverlay());
        auto* spin = child<QDoubleSpinBox>(dock, "sampleDistanceSpinBox");
        QCOMPARE(spin->minimum(), 0.05);
        QCOMPARE(spin->maximum(), 10.0);
        QCOMPARE(spin->decimals(), 3);
        auto* vram = child<QDoubleSpinBox>(dock, "vramBudgetSpinBox");
        QCOMPARE(vram->minimum(), 16.0);
        QCOMPARE(vram->maximum(), 65536.0);
        QCOMPARE(child<QLabel>(dock, "contextScaleLabel")->text(), QString("—"));
    }

    // The spin box offers what the volume allows, no less: a scene saved from
    // the dock passes the sample-distance check when it is loaded again.
    void sampleDistanceRangeFollowsTheVolume() {
        RenderingDock dock;
        dock.setSampleDistanceRange(0.5 / 16, 812.5);
        auto* spin = child<QDoubleSpinBox>(dock, "sampleDistanceSpinBox");
        QCOMPARE(spin->minimum(), 0.032);
        QCOMPARE(spin->maximum(), 812.5);
    }

    void modeComboMapsToRenderMode() {
        RenderingDock dock;
        QSignalSpy changed(&dock, &RenderingDock::modeChanged);
        auto* combo = child<QComboBox>(dock, "renderModeCombo");
        QCOMPARE(combo->count(), 3);
        QCOMPARE(combo->itemText(0), QString("Hybrid"));
        QCOMPARE(combo->itemText(1), QString("CPU only"));
        QCOMPARE(combo->itemText(2), QString("GPU only"));
        combo->setCurrentIndex(2);
        QCOMPARE(changed.count(), 1);
        QCOMPARE(changed.last().first().value<RenderMode>(), RenderMode::Gpu);
        QCOMPARE(dock.mode(), RenderMode::Gpu);
        // No CPU pixels in GPU-only mode: nothing to keep or outline.
        QVERIFY(!child<QCheckBox>(dock, "keepFullResolutionCheckBox")->isEnabled());
        QVERIFY(!child<QCheckBox>(dock, "showFullResolutionOverlayCheckBox")->isEnabled());
        combo->setCurrentIndex(1);
        QCOMPARE(changed.last().first().value<RenderMode>(), RenderMode::Cpu);
        QVERIFY(!child<QDoubleSpinBox>(dock, "vramBudgetSpinBox")->isEnabled());
        dock.setMode(RenderMode::Hybrid);
        QCOMPARE(changed.count(), 2);
        QCOMPARE(combo->currentIndex(), 0);
        QVERIFY(child<QCheckBox>(dock, "keepFullResolutionCheckBox")->isEnabled());
    }

    void sampleDistanceDefaultsToTheVoxelDiagonal() {
        RenderingDock dock;
        QSignalSpy changed(&dock, &RenderingDock::sampleDistanceChanged);
        auto* spin = child<QDoubleSpinBox>(dock, "sampleDistanceSpinBox");
        auto* useDiagonal = child<QCheckBox>(dock, "sampleDistanceAutoCheckBox");
        dock.setVoxelDiagonal(0.974);
        QCOMPARE(spin->value(), 0.974);
        QVERIFY(useDiagonal->isChecked());
        QVERIFY(!spin->isEnabled());
        QCOMPARE(changed.count(), 0);

        useDiagonal->click();
        QCOMPARE(changed.count(), 1);
        QCOMPARE(optionalArg(changed), std::optional(0.974));
        QVERIFY(spin->isEnabled());
        spin->setValue(0.5);
        QCOMPARE(optionalArg(changed), std::optional(0.5));
        QCOMPARE(dock.sampleDistance(), std::optional(0.5));
        useDiagonal->click();
        QCOMPARE(optionalArg(changed), std::optional<double>());
        QCOMPARE(spin->value(), 0.974);
    }

    void vramBudgetIsNullWhenFromTheDriver() {
        RenderingDock dock;
        QSignalSpy changed(&dock, &RenderingDock::vramBudgetChanged);
        auto* spin = child<QDoubleSpinBox>(dock, "vramBudgetSpinBox");
        auto* fromDriver = child<QCheckBox>(dock, "vramBudgetAutoCheckBox");
        QVERIFY(fromDriver->isChecked());
        fromDriver->click();
        QCOMPARE(optionalArg(changed), std::optional(1024.0));
        spin->setValue(256);
        QCOMPARE(optionalArg(changed), std::optional(256.0));
        fromDriver->click();
        QCOMPARE(optionalArg(changed), std::optional<double>());
        QCOMPARE(changed.count(), 3);
        dock.setVramBudgetMiB(512.0);
        QCOMPARE(dock.vramBudgetMiB(), std::optional(512.0));
        QVERIFY(!fromDriver->isChecked());
        QCOMPARE(changed.count(), 3);
    }

    void checkBoxesSignalTheirState() {
        RenderingDock dock;
        QSignalSpy keep(&dock, &RenderingDock::keepFullResolutionChanged);
        QSignalSpy overlay(&dock, &RenderingDock::overlayChanged);
        QSignalSpy jitter(&dock, &RenderingDock::rayJitterChanged);
        child<QCheckBox>(dock, "keepFullResolutionCheckBox")->click();
        child<QCheckBox>(dock, "showFullResolutionOverlayCheckBox")->click();
        child<QCheckBox>(dock, "rayJitterCheckBox")->click();
        QCOMPARE(jitter.count(), 1);
        QCOMPARE(jitter.last().first().toBool(), !Scene{}.rayJitter);
        QCOMPARE(keep.count(), 1);
        QCOMPARE(keep.last().first().toBool(), false);
        QCOMPARE(overlay.count(), 1);
        QCOMPARE(overlay.last().first().toBool(), true);
    }

    void settersDoNotEmit() {
        RenderingDock dock;
        QSignalSpy mode(&dock, &RenderingDock::modeChanged);
        QSignalSpy distance(&dock, &RenderingDock::sampleDistanceChanged);
        QSignalSpy budget(&dock, &RenderingDock::vramBudgetChanged);
        QSignalSpy keep(&dock, &RenderingDock::keepFullResolutionChanged);
        QSignalSpy overlay(&dock, &RenderingDock::overlayChanged);
        QSignalSpy jitter(&dock, &RenderingDock::rayJitterChanged);
        Scene scene;
        scene.rayJitter = !scene.rayJitter;
        scene.mode = RenderMode::Gpu;
        scene.sampleDistance = 1.73;
        scene.vramBudgetMiB = 256;
        dock.setScene(scene);
        dock.setVoxelDiagonal(2.0);
        dock.setKeepFullResolution(false);
        dock.setShowFullResolutionOverlay(true);
        dock.setSampleDistance(std::nullopt);
        dock.setVramBudgetMiB(std::nullopt);
        dock.setMode(RenderMode::Cpu);
        for (const QSignalSpy* spy : {&mode, &distance, &budget, &keep, &overlay, &jitter})
            QCOMPARE(spy->count(), 0);
        QCOMPARE(dock.rayJitter(), scene.rayJitter);
        dock.setScene(scene);
        QCOMPARE(dock.mode(), RenderMode::Gpu);
        QCOMPARE(dock.sampleDistance(), std::optional(1.73));
        QCOMPARE(dock.vramBudgetMiB(), std::optional(256.0));
        QVERIFY(!dock.keepFullResolution());
        QVERIFY(dock.showFullResolutionOverlay());
    }

    void contextInfoShowsScaleDimsAndGpu() {
        RenderingDock dock;
        auto* label = child<QLabel>(dock, "contextScaleLabel");
        dock.setContextInfo(0.5, Dims{256, 256, 180}, "llvmpipe");
        QVERIFY2(label->text().contains("0.500"), qPrintable(label->text()));
        QVERIFY(label->text().contains("256×256×180"));
        QVERIFY(label->text().contains("llvmpipe"));
        dock.clearContextInfo();
        QCOMPARE(label->text(), QString("—"));
    }

    void showsInAWindow() {
        RenderingDock dock;
        dock.show();
        QVERIFY(QTest::qWaitForWindowExposed(&dock));
        QVERIFY(!dock.grab().isNull());
    }

    // The gradient-opacity table: added and edited points reach the scene's
    // shading; a table that breaks the scene file's rules is refused with a
    // message, nothing emitted; setShading fills it silently.
    void gradientOpacityPointsAreEditedAndChecked() {
        RenderingDock dock;
        auto* table = child<QTableWidget>(dock, "gradientOpacityTable");
        auto* add = child<QPushButton>(dock, "gradientOpacityAddButton");
        auto* remove = child<QPushButton>(dock, "gradientOpacityRemoveButton");
        auto* error = child<QLabel>(dock, "gradientOpacityErrorLabel");
        QVERIFY(table && add && remove && error);
        for (QWidget* w : std::initializer_list<QWidget*>{table, add, remove, error})
            QCOMPARE(w->accessibleName(), w->objectName());
        QSignalSpy changed(&dock, &RenderingDock::shadingChanged);
        add->click();
        add->click();
        QCOMPARE(changed.size(), 2);
        QCOMPARE(dock.shading().gradientOpacity, (std::vector<std::pair<double, double>>{{0, 1}, {100, 1}}));
        table->item(0, 1)->setText("0"); // flat regions clear, edges kept: VTK's usual ramp
        QCOMPARE(changed.size(), 3);
        QCOMPARE(changed.last().first().value<Shading>().gradientOpacity,
                 (std::vector<std::pair<double, double>>{{0, 0}, {100, 1}}));
        QVERIFY(error->isHidden());

        table->item(1, 0)->setText("-5"); // not above the point before it
        QCOMPARE(changed.size(), 3);
        QVERIFY(!error->isHidden());
        QVERIFY2(error->text().contains("gradient_opacity"), qPrintable(error->text()));
        QCOMPARE(dock.shading().gradientOpacity, (std::vector<std::pair<double, double>>{{0, 0}, {100, 1}}));
        table->item(1, 0)->setText("lots");
        QCOMPARE(changed.size(), 3);
        table->item(1, 0)->setText("250");
        QCOMPARE(changed.size(), 4);
        QVERIFY(error->isHidden());

        table->setCurrentCell(0, 0);
        remove->click();
        QCOMPARE(dock.shading().gradientOpacity, (std::vector<std::pair<double, double>>{{250, 1}}));
        QCOMPARE(changed.size(), 5);

        Scene scene;
        scene.shading.gradientOpacity = {{10, 0.2}, {80, 0.9}};
        dock.setScene(scene);
        QCOMPARE(changed.size(), 5);
        QCOMPARE(table->rowCount(), 2);
        QCOMPARE(table->item(1, 1)->text(), QString("0.9"));
        QCOMPARE(dock.shading().gradientOpacity, scene.shading.gradientOpacity);
    }
};

QTEST_MAIN(TestRenderingDock)
#include "tst_renderingdock.moc"
