// The lens dock: presets from lens.json, the "skin outside, bone and
// vessels inside" preset, editing points, refused edits, on/off.
#include "LensDock.h"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QPushButton>
#include <QTabWidget>
#include <QTableWidget>
#include <QTest>

#include <optional>

using namespace fovea;

namespace {

const QString SkinBoneVessels = QStringLiteral("Skin outside, bone and vessels inside");

template <typename W> W* child(QWidget& dock, const char* name) {
    W* w = dock.findChild<W*>(name);
    if (!w)
        qFatal("no %s in the dock", name);
    return w;
}

// Every lensChanged the dock emitted, in order.
struct Emitted {
    QList<std::optional<TransferFunction>> tfs;
    explicit Emitted(LensDock& dock) {
        QObject::connect(&dock, &LensDock::lensChanged, &dock,
                         [this](const std::optional<TransferFunction>& tf) { tfs << tf; });
    }
};

void setCell(QTableWidget* table, int row, int column, const QString& text) {
    table->item(row, column)->setText(text); // as the item delegate does after an edit
}

bool hasOpacityPoint(const TransferFunction& tf, double value, double opacity) {
    for (const auto& p : tf.opacityPoints())
        if (p.value == value && p.opacity == opacity)
            return true;
    return false;
}

const LensPreset* findPreset(const QList<LensPreset>& presets, const QString& name) {
    for (const LensPreset& p : presets)
        if (p.name == name)
            return &p;
    return nullptr;
}

} // namespace

class TestLensDock : public QObject {
    Q_OBJECT

  private slots:
    void everyPartHasItsNameTwice() {
        LensDock dock;
        QCOMPARE(dock.objectName(), QString("lensDock"));
        QCOMPARE(dock.accessibleName(), QString("lensDock"));
        for (const char* name : {"lensEnabledCheckBox", "lensPresetCombo", "lensOpacityTable", "lensColorTable",
                                 "lensAddPointButton", "lensRemovePointButton", "lensErrorLabel"}) {
            QWidget* w = dock.findChild<QWidget*>(name);
            QVERIFY2(w, name);
            QCOMPARE(w->accessibleName(), QString(name));
        }
    }

    void presetsLoadAndParse() {
        QFile file(FOVEA_SOURCE_DIR "/resources/presets/lens.json");
        QVERIFY(file.open(QIODevice::ReadOnly));
        const QJsonArray entries = QJsonDocument::fromJson(file.readAll()).array();
        QVERIFY(entries.size() >= 5);
        for (const QJsonValue& v : entries) {
            QString error;
            QVERIFY2(TransferFunction::fromJson(v.toObject()["tf"], &error), qPrintable(error));
        }
        const QList<LensPreset> presets = lensPresets();
        QCOMPARE(presets.size(), entries.size());
        for (const char* name : {"Skin outside, bone and vessels inside", "Bone", "Vessels (CT angio)", "Lung",
                                 "Soft tissue"})
            QVERIFY2(findPreset(presets, name), name);
        LensDock dock;
        auto* combo = child<QComboBox>(dock, "lensPresetCombo");
        QCOMPARE(combo->count(), presets.size() + 1); // and "Custom"
        QCOMPARE(combo->itemText(1), presets[0].name);
    }

    void skinBoneAndVesselsPresetShowsWhatItSays() {
        const QList<LensPreset> presets = lensPresets();
        const LensPreset* p = findPreset(presets, SkinBoneVessels);
        QVERIFY(p);
        QCOMPARE(p->tf.opacityAt(40), 0.0);   // soft tissue clear
        QCOMPARE(p->tf.opacityAt(-100), 0.0); // fat clear
        QVERIFY(p->tf.opacityAt(300) >= 0.8); // bone (and contrast) opaque
        QVERIFY(p->tf.opacityAt(200) >= 0.5); // contrast-filled vessels
        QVERIFY(p->tf.opacityAt(900) >= 0.8); // cortical bone
        // Vessels are red, bone is not.
        QVERIFY(p->tf.colorAt(200).r > 2 * p->tf.colorAt(200).g);
        QVERIFY(p->tf.colorAt(900).g > 0.8);
    }

    void startsOffWithTheFirstPresetInTheEditor() {
        LensDock dock;
        QVERIFY(!dock.lens());
        QCOMPARE(dock.transferFunction(), lensPresets().first().tf);
        QCOMPARE(child<QComboBox>(dock, "lensPresetCombo")->currentIndex(), 1);
        QCOMPARE(child<QTableWidget>(dock, "lensOpacityTable")->rowCount(),
                 int(lensPresets().first().tf.opacityPoints().size()));
        QVERIFY(child<QLabel>(dock, "lensErrorLabel")->isHidden());
    }

    void enablingEmitsTheTfAndDisablingEmitsNullopt() {
        LensDock dock;
        Emitted emitted(dock);
        child<QCheckBox>(dock, "lensEnabledCheckBox")->click();
        QCOMPARE(emitted.tfs.size(), 1);
        QVERIFY(emitted.tfs[0]);
        QCOMPARE(*emitted.tfs[0], dock.transferFunction());
        child<QCheckBox>(dock, "lensEnabledCheckBox")->click();
        QCOMPARE(emitted.tfs.size(), 2);
        QVERIFY(!emitted.tfs[1]);
        QVERIFY(!dock.lens());
    }

    void choosingAPresetTurnsTheLensOnWithIt() {
        LensDock dock;
        Emitted emitted(dock);
        auto* combo = child<QComboBox>(dock, "lensPresetCombo");
        const int bone = combo->findText("Bone");
        QVERIFY(bone > 0);
        combo->setCurrentIndex(bone);
        emit combo->activated(bone); // what a user's pick sends
        QCOMPARE(emitted.tfs.size(), 1);
        QVERIFY(emitted.tfs[0]);
        QCOMPARE(*emitted.tfs[0], findPreset(lensPresets(), "Bone")->tf);
        QVERIFY(child<QCheckBox>(dock, "lensEnabledCheckBox")->isChecked());
    }

    // Bone and vessels read better shaded: their presets carry a shading
    // block, which the lens is cast with; the others shade as the primary TF.
    void boneAndVesselPresetsShade() {
        LensDock dock;
        auto* combo = child<QComboBox>(dock, "lensPresetCombo");
        const QList<LensPreset> presets = lensPresets();
        for (const char* name : {"Bone", "Vessels (CT angio)"}) {
            const LensPreset* preset = findPreset(presets, name);
            QVERIFY(preset && preset->shading && preset->shading->enabled);
            combo->setCurrentIndex(combo->findText(name));
            QCOMPARE(dock.lensShading(), preset->shading);
        }
        combo->setCurrentIndex(combo->findText(SkinBoneVessels));
        QVERIFY(!dock.lensShading());
    }

    void editingAPointEmitsATfWithThatPoint() {
        LensDock dock;
        dock.setLens(lensPresets().first().tf);
        Emitted emitted(dock);
        auto* table = child<QTableWidget>(dock, "lensOpacityTable");
        setCell(table, 1, 0, "120");
        setCell(table, 1, 1, "0.42");
        QVERIFY(!emitted.tfs.isEmpty());
        QVERIFY(emitted.tfs.last());
        QVERIFY(hasOpacityPoint(*emitted.tfs.last(), 120, 0.42));
        QCOMPARE(emitted.tfs.last()->opacityAt(120), 0.42);
        QCOMPARE(child<QComboBox>(dock, "lensPresetCombo")->currentIndex(), 0); // "Custom" now

        auto* colors = child<QTableWidget>(dock, "lensColorTable");
        setCell(colors, 0, 1, "0.25");
        QCOMPARE(emitted.tfs.last()->colorPoints().front().color.r, 0.25);
    }

    void invalidEditsAreRefusedWithAMessage() {
        LensDock dock;
        dock.setLens(lensPresets().first().tf);
        const TransferFunction before = dock.transferFunction();
        Emitted emitted(dock);
        auto* table = child<QTableWidget>(dock, "lensOpacityTable");
        auto* error = child<QLabel>(dock, "lensErrorLabel");
        setCell(table, 2, 1, "abc");
        QVERIFY(emitted.tfs.isEmpty());
        QVERIFY(!error->isHidden());
        QVERIFY2(error->text().contains("point 3") && error->text().contains("'abc'"), qPrintable(error->text()));
        QCOMPARE(dock.transferFunction(), before); // the last valid TF stays

        setCell(table, 2, 1, "1.5");
        QVERIFY(emitted.tfs.isEmpty());
        QVERIFY2(error->text().contains("0 to 1"), qPrintable(error->text()));
        setCell(table, 2, 0, "nan");
        QVERIFY(emitted.tfs.isEmpty());

        auto* colors = child<QTableWidget>(dock, "lensColorTable");
        setCell(table, 2, 0, "300");
        setCell(table, 2, 1, "0.9");
        QCOMPARE(emitted.tfs.size(), 1); // fixed: emitted again, message gone
        QVERIFY(error->isHidden());
        setCell(colors, 1, 2, "-0.1");
        QCOMPARE(emitted.tfs.size(), 1);
        QVERIFY2(error->text().startsWith("Colour point 2"), qPrintable(error->text()));
    }

    void addAndRemovePoints() {
        LensDock dock;
        dock.setLens(lensPresets().first().tf);
        const size_t points = dock.transferFunction().opacityPoints().size();
        Emitted emitted(dock);
        auto* table = child<QTableWidget>(dock, "lensOpacityTable");
        table->setCurrentCell(1, 0);
        child<QPushButton>(dock, "lensAddPointButton")->click();
        QCOMPARE(table->rowCount(), int(points + 1));
        QCOMPARE(emitted.tfs.size(), 1);
        QCOMPARE(emitted.tfs.last()->opacityPoints().size(), points + 1);
        // The new point sits on the curve between its neighbours.
        const TransferFunction before = lensPresets().first().tf;
        const auto added = emitted.tfs.last()->opacityPoints()[2];
        QCOMPARE(added.value, 0.5 * (before.opacityPoints()[1].value + before.opacityPoints()[2].value));
        QCOMPARE(added.opacity, before.opacityAt(added.value));

        table->clearSelection();
        table->setCurrentCell(2, 0);
        child<QPushButton>(dock, "lensRemovePointButton")->click();
        QCOMPARE(emitted.tfs.size(), 2);
        QCOMPARE(*emitted.tfs.last(), before);

        // The colour tab's buttons act on the colour table.
        child<QTabWidget>(dock, "lensTableTabs")->setCurrentIndex(1);
        auto* colors = child<QTableWidget>(dock, "lensColorTable");
        const int colorRows = colors->rowCount();
        child<QPushButton>(dock, "lensAddPointButton")->click();
        QCOMPARE(colors->rowCount(), colorRows + 1);
        QCOMPARE(table->rowCount(), int(points));
    }

    void theLastPointCannotBeRemoved() {
        LensDock dock;
        dock.setLens(TransferFunction({{0, 0.5}}, {{0, {1, 1, 1}}}));
        Emitted emitted(dock);
        auto* table = child<QTableWidget>(dock, "lensOpacityTable");
        table->setCurrentCell(0, 0);
        child<QPushButton>(dock, "lensRemovePointButton")->click();
        QCOMPARE(table->rowCount(), 1);
        QVERIFY(emitted.tfs.isEmpty());
        QVERIFY(!child<QLabel>(dock, "lensErrorLabel")->text().isEmpty());
    }

    void setLensDoesNotEmit() {
        LensDock dock;
        Emitted emitted(dock);
        const TransferFunction tf({{-100, 0}, {250, 0.6}}, {{-100, {0, 0, 1}}, {250, {1, 0, 0}}});
        dock.setLens(tf);
        QVERIFY(dock.lens());
        QCOMPARE(*dock.lens(), tf);
        QCOMPARE(child<QTableWidget>(dock, "lensOpacityTable")->rowCount(), 2);
        QCOMPARE(child<QTableWidget>(dock, "lensOpacityTable")->item(1, 1)->text(), QString("0.6"));
        QCOMPARE(child<QComboBox>(dock, "lensPresetCombo")->currentIndex(), 0);
        dock.setLens(std::nullopt);
        QVERIFY(!dock.lens());
        QCOMPARE(dock.transferFunction(), tf); // the editor keeps it for next time
        dock.setLens(lensPresets()[1].tf);
        QCOMPARE(child<QComboBox>(dock, "lensPresetCombo")->currentIndex(), 2);
        QVERIFY(emitted.tfs.isEmpty());
    }
};

QTEST_MAIN(TestLensDock)
#include "tst_lensdock.moc"
