// The hybrid frame in the real MainWindow under Xvfb (issue 6): the ROI's
// pixels are the CPU's full-resolution render, pixels the ROI never covered
// are the GPU context, what was computed is kept while the camera stands
// still and dropped when it moves, both passes follow window/level, modes
// switch, a saved scene comes back as the same frame, and the ROI border
// shows no seam beyond the context's own error. Issue 15: the window and
// `fovea render` give the same bytes for the same scene in every mode,
// progressive refinement ends on the CPU-only frame, and a context volume
// that cannot be built is reported in the window. Issue 14: the Shading
// group shades both passes, and shaded scenes give the same bytes too.
// Issue 18: `fovea render` through the volume cache gives the in-memory frame.
#include "CpuSceneRenderer.h"
#include "FoveaProcess.h"
#include "ImageCheck.h"
#include "WorkstationCheck.h"
#include "MainWindow.h"
#include "ShadingGroup.h"
#include "VolumeLoader.h"
#include "VolumeView.h"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QGroupBox>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QListWidget>
#include <QMouseEvent>
#include <QPushButton>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>

#include <cmath>

using namespace fovea;

namespace {

constexpr int Timeout = test::WorkstationTimeout;
using test::cpuFrame;
using test::sameRegion;

void send(QWidget* w, QEvent::Type type, QPoint pos, Qt::MouseButton button, Qt::MouseButtons buttons) {
    QMouseEvent e(type, QPointF(pos), w->mapToGlobal(QPointF(pos)), button, buttons, Qt::NoModifier);
    QApplication::sendEvent(w, &e);
}

void drag(QWidget* w, QPoint from, QPoint to, Qt::MouseButton button = Qt::LeftButton) {
    send(w, QEvent::MouseButtonPress, from, button, button);
    for (int i = 1; i <= 8; ++i)
        send(w, QEvent::MouseMove, from + (to - from) * i / 8, Qt::NoButton, button);
    send(w, QEvent::MouseButtonRelease, to, button, Qt::NoButton);
}

QPoint centre(PixelRect r) { return {r.x + r.width / 2, r.y + r.height / 2}; }

} // namespace

class TestHybridWorkstation : public QObject {
    Q_OBJECT
    std::unique_ptr<MainWindow> m_window;

    MainWindow& window() { return *m_window; }
    VolumeView* view() { return m_window->view(); }
    bool waitIdle() { return test::waitIdle(*m_window); }

  private slots:
    void initTestCase() { QCoreApplication::setOrganizationName("FoveaTests"); }

    void init() {
        m_window = test::openTinyPhantom({1000, 640});
        QVERIFY(m_window);
        QVERIFY(waitIdle());
    }

    void cleanup() { m_window.reset(); }

    void roiPixelsAreTheCpuRenderAndTheRestIsTheContext() {
        const Scene scene = window().scene();
        QCOMPARE(scene.mode, RenderMode::Hybrid);
        QVERIFY(scene.roi);
        const PixelRect roi = *scene.roi;
        const QImage frame = view()->lastFrame();
        const QImage cpu = cpuFrame(scene);
        const QImage context = window().controller()->contextImage();
        QVERIFY(sameRegion(frame, cpu, roi));
        QVERIFY(!sameRegion(frame, context, roi)); // the ROI really is CPU work (the passes differ slightly)
        QVERIFY(sameRegion(frame, context, {0, 0, frame.width(), roi.y}));
        QVERIFY(sameRegion(frame, context, {0, roi.y + roi.height, frame.width(), frame.height() - roi.y - roi.height}));
        QCOMPARE(window().controller()->cache().heldPixels(), roi.area());
    }

    void aDraggedRoiGrowsTheSharpAreaAndComingBackCostsNothing() {
        const PixelRect first = *window().scene().roi;
        drag(view(), centre(first), centre(first) + QPoint(first.width / 2, 0));
        QVERIFY(waitIdle());
        const PixelRect second = *window().scene().roi;
        QCOMPARE(second.x, first.x + first.width / 2);
        const QImage frame = view()->lastFrame();
        const QImage cpu = cpuFrame(window().scene());
        QVERIFY(sameRegion(frame, cpu, second));
        QVERIFY(sameRegion(frame, cpu, first)); // kept: the camera stood still
        QCOMPARE(window().controller()->cache().heldPixels(), first.area() + int64_t(first.width / 2) * first.height);
        const QImage context = window().controller()->contextImage();
        QVERIFY(sameRegion(frame, context, {0, 0, first.x, frame.height()})); // never covered

        const int64_t cpuPixels = window().controller()->cpuPixelsRendered();
        drag(view(), centre(second), centre(second) - QPoint(first.width / 2, 0));
        QVERIFY(waitIdle());
        QCOMPARE(*window().scene().roi, first);
        QCOMPARE(window().controller()->cpuPixelsRendered(), cpuPixels); // nothing redone
        QCOMPARE(view()->lastFrame(), frame);
    }

    void rotatingClearsTheCache() {
        const PixelRect roi = *window().scene().roi;
        drag(view(), centre(roi), centre(roi) + QPoint(roi.width / 3, 0)); // widen the sharp area
        QVERIFY(waitIdle());
        QVERIFY(window().controller()->cache().heldPixels() > roi.area());
        const QImage before = view()->lastFrame();
        const PixelRect moved = *window().scene().roi;
        drag(view(), {20, 20}, {60, 30}); // outside the ROI: rotate
        QVERIFY(waitIdle());
        QVERIFY(view()->lastFrame() != before);
        QCOMPARE(window().controller()->cache().heldPixels(), moved.area());
        const QImage frame = view()->lastFrame();
        QVERIFY(sameRegion(frame, cpuFrame(window().scene()), moved));
    }

    void windowLevelChangesBothPasses() {
        const QImage contextBefore = window().controller()->contextImage();
        window().findChild<QDoubleSpinBox*>("levelSpinBox")->setValue(300);
        QVERIFY(waitIdle());
        QTRY_COMPARE_WITH_TIMEOUT(window().scene().tf.windowLevel()->level, 300.0, Timeout);
        QVERIFY(waitIdle());
        QVERIFY(window().controller()->contextImage() != contextBefore);
        QVERIFY(sameRegion(view()->lastFrame(), cpuFrame(window().scene()), *window().scene().roi));
    }

    void modesSwitch() {
        auto* mode = window().findChild<QComboBox*>("renderModeCombo");
        mode->setCurrentIndex(mode->findData(int(RenderMode::Gpu)));
        QVERIFY(waitIdle());
        QCOMPARE(window().scene().mode, RenderMode::Gpu);
        QCOMPARE(view()->lastFrame(), window().controller()->contextImage());
        QVERIFY(!view()->roi()); // no lens in GPU-only mode

        mode->setCurrentIndex(mode->findData(int(RenderMode::Cpu)));
        QVERIFY(waitIdle());
        QTRY_COMPARE_WITH_TIMEOUT(view()->lastFrame(), cpuFrame(window().scene()), Timeout);

        mode->setCurrentIndex(mode->findData(int(RenderMode::Hybrid)));
        QVERIFY(waitIdle());
        QVERIFY(view()->roi());
        QVERIFY(sameRegion(view()->lastFrame(), cpuFrame(window().scene()), *window().scene().roi));
    }

    void aSavedSceneComesBackAsTheSameFrame() {
        const PixelRect roi = *window().scene().roi;
        drag(view(), {30, 30}, {80, 50}); // a camera of its own
        QVERIFY(waitIdle());
        const QImage saved = view()->lastFrame();
        QTemporaryDir dir;
        const QString path = dir.filePath("scene.json");
        QVERIFY(window().saveScene(path));
        drag(view(), {30, 30}, {130, 90});
        drag(view(), centre(roi), centre(roi) + QPoint(25, 10));
        QVERIFY(waitIdle());
        QVERIFY(view()->lastFrame() != saved);
        QVERIFY(window().loadScene(path));
        QVERIFY(waitIdle());
        QCOMPARE(*window().scene().roi, roi);
        QCOMPARE(view()->lastFrame(), saved);
    }

    void theRoiBorderShowsNoSeamBeyondTheContextError_data() {
        QTest::addColumn<QString>("classification");
        QTest::addColumn<QString>("blend");
        QTest::addColumn<QString>("cuts"); // scene keys, as JSON
        const QString none = QStringLiteral("{}");
        // A crop whose left and lower faces, and a clip plane whose diagonal, cross the ROI.
        const QString crop = QStringLiteral(R"({"crop": [-144, 30, -144, 144, -101, 20]})");
        const QString clip = QStringLiteral(R"({"clip_planes": [{"origin": [0, 0, 0], "normal": [0.7, 0, 0.7]}]})");
        QTest::newRow("post") << QStringLiteral("post") << QStringLiteral("composite") << none;
        QTest::newRow("preintegrated") << QStringLiteral("preintegrated") << QStringLiteral("composite") << none;
        QTest::newRow("mip") << QStringLiteral("post") << QStringLiteral("mip") << none;
        QTest::newRow("post cropped") << QStringLiteral("post") << QStringLiteral("composite") << crop;
        QTest::newRow("post clipped") << QStringLiteral("post") << QStringLiteral("composite") << clip;
        QTest::newRow("mip clipped") << QStringLiteral("post") << QStringLiteral("mip") << clip;
    }
    void theRoiBorderShowsNoSeamBeyondTheContextError() {
        QFETCH(QString, classification);
        QFETCH(QString, blend);
        QFETCH(QString, cuts);
        // A context at half resolution or less: its own error is real.
        auto* budget = window().findChild<QDoubleSpinBox*>("vramBudgetSpinBox");
        auto* automatic = window().findChild<QWidget*>("vramBudgetAutoCheckBox");
        QVERIFY(budget && automatic);
        QJsonObject json = window().sceneJson();
        json["classification"] = classification;
        json["blend"] = blend;
        json["vram_budget_mib"] = 0.1;
        const QJsonObject cutKeys = QJsonDocument::fromJson(cuts.toUtf8()).object();
        for (auto key = cutKeys.begin(); key != cutKeys.end(); ++key)
            json[key.key()] = key.value();
        window().setSceneJson(json);
        QCOMPARE(window().scene().cuts.empty(), cutKeys.isEmpty());
        QTRY_VERIFY_WITH_TIMEOUT(window().controller()->contextScale() &&
                                     window().controller()->contextScale()->factor < 0.7,
                                 Timeout);
        QVERIFY(waitIdle());
        const PixelRect roi = *window().scene().roi;
        const QImage frame = view()->lastFrame();
        const QImage cpu = cpuFrame(window().scene());
        const QImage context = window().controller()->contextImage();
        auto grey = [](const QImage& img, int x, int y) { return double(qGray(img.pixel(x, y))); };
        // Across the left and right borders: the composed frame's jump against
        // the full-resolution image's own jump, and the context's error there.
        double seam = 0, natural = 0, contextError = 0;
        int n = 0;
        for (int y = roi.y; y < roi.y + roi.height; ++y)
            for (auto [inside, outside] : {std::pair{roi.x, roi.x - 1}, {roi.x + roi.width - 1, roi.x + roi.width}}) {
                seam += std::abs(grey(frame, inside, y) - grey(frame, outside, y));
                natural += std::abs(grey(cpu, inside, y) - grey(cpu, outside, y));
                contextError += std::abs(grey(context, outside, y) - grey(cpu, outside, y));
                ++n;
            }
        seam /= n;
        natural /= n;
        contextError /= n;
        qInfo("across the ROI border: step %.2f, full-resolution step %.2f, context error %.2f (grey levels)", seam,
              natural, contextError);
        QVERIFY(contextError > 0.1); // the context really differs
        QVERIFY(seam <= natural + contextError + 0.5);
        json["classification"] = QStringLiteral("post"); // the suite's setting
        json["blend"] = QStringLiteral("composite");
        json.remove("crop");
        json.remove("clip_planes");
        window().setSceneJson(json);
        QVERIFY(waitIdle());
    }

    // The same scene, from the window and from `fovea render`: the same
    // bytes (one planner, one compose). The context is downsampled, so the
    // hybrid frame is not the CPU frame.
    void theWindowAndTheCommandLineGiveTheSameFrame_data() {
        QTest::addColumn<QString>("mode");
        QTest::addColumn<bool>("lens");
        QTest::addColumn<int>("raysPerPixel");
        QTest::addColumn<bool>("shaded");
        QTest::addColumn<bool>("preintegrated");
        QTest::addColumn<QString>("blend");
        QTest::addColumn<QString>("lensBlend"); // empty: none of its own
        QTest::newRow("hybrid") << "hybrid" << false << 1 << false << false << "composite" << "";
        QTest::newRow("cpu") << "cpu" << false << 1 << false << false << "composite" << "";
        QTest::newRow("gpu") << "gpu" << false << 1 << false << false << "composite" << "";
        QTest::newRow("lens") << "hybrid" << true << 1 << false << false << "composite" << "";
        QTest::newRow("oversampling") << "hybrid" << false << 4 << false << false << "composite" << "";
        QTest::newRow("shaded") << "hybrid" << false << 1 << true << false << "composite" << "";
        QTest::newRow("shaded lens") << "hybrid" << true << 1 << true << false << "composite" << "";
        QTest::newRow("preintegrated shaded lens") << "hybrid" << true << 1 << true << true << "composite" << "";
        QTest::newRow("mip") << "hybrid" << false << 4 << false << false << "mip" << "";
        QTest::newRow("minip cpu") << "cpu" << false << 1 << false << false << "minip" << "";
        QTest::newRow("average gpu") << "gpu" << false << 1 << false << false << "average" << "";
        QTest::newRow("mip lens over composite") << "hybrid" << true << 1 << true << false << "composite" << "mip";
    }
    void theWindowAndTheCommandLineGiveTheSameFrame() {
        QFETCH(QString, mode);
        QFETCH(bool, lens);
        QFETCH(int, raysPerPixel);
        QFETCH(bool, shaded);
        QFETCH(bool, preintegrated);
        QFETCH(QString, blend);
        QFETCH(QString, lensBlend);
        QJsonObject json = window().sceneJson();
        json["mode"] = mode;
        json["blend"] = blend;
        json["lens_blend"] = lensBlend.isEmpty() ? QJsonValue(QJsonValue::Null) : QJsonValue(lensBlend);
        json["classification"] = preintegrated ? "preintegrated" : "post";
        json["vram_budget_mib"] = 0.1;
        json["oversampling"] = QJsonObject{{"rays_per_pixel", raysPerPixel}, {"step_factor", 1}};
        if (lens)
            json["lens_tf"] = TransferFunction::fromWindowLevel({300, 900}).toJson();
        if (shaded) {
            json["shading"] = QJsonObject{{"enabled", true}};
            if (lens) // the lens with its own, stronger highlights
                json["lens_shading"] = QJsonObject{{"enabled", true}, {"specular", 0.6}, {"specular_power", 40}};
        }
        window().setSceneJson(json);
        QTRY_VERIFY_WITH_TIMEOUT(mode == "cpu" || (window().controller()->contextScale() &&
                                                   window().controller()->contextScale()->factor < 1),
                                 Timeout);
        QVERIFY(waitIdle());
        const QImage shown = view()->lastFrame().convertToFormat(QImage::Format_RGB888);
        QTemporaryDir dir;
        const QString scenePath = dir.filePath("scene.json"), png = dir.filePath("frame.png");
        QVERIFY(window().saveScene(scenePath));
        const test::ProcessRun run = test::runFovea({"render", scenePath, "--out", png});
        QVERIFY2(run.code == 0, run.err.constData());
        const QImage rendered = QImage(png).convertToFormat(QImage::Format_RGB888);
        QCOMPARE(rendered.size(), shown.size());
        if (rendered != shown) // saves both and their difference
            test::matches(rendered, shown, 1e9, QStringLiteral("gui-vs-cli-%1").arg(QTest::currentDataTag()));
        QVERIFY(rendered == shown);
        if (preintegrated || blend != "composite" || !lensBlend.isEmpty()) { // the suite's setting again
            json["classification"] = "post";
            json["blend"] = "composite";
            json["lens_blend"] = QJsonValue(QJsonValue::Null);
            window().setSceneJson(json);
            QVERIFY(waitIdle());
        }
    }

    // The Rendering dock's Shading group drives the scene: the frame shades
    // in both passes (the ROI is still the CPU pass's), and back off it is
    // the unshaded frame again. The choice is kept for the next session.
    void theShadingGroupShadesBothPasses() {
        auto* group = window().findChild<QGroupBox*>("shadingGroup");
        auto* specular = window().findChild<QDoubleSpinBox*>("shadingSpecularSpinBox");
        QVERIFY(group && specular && group->isCheckable() && !group->isChecked());
        QCOMPARE(group->accessibleName(), QStringLiteral("shadingGroup"));
        const QImage flat = view()->lastFrame();
        const QImage flatContext = window().controller()->contextImage();
        group->setChecked(true);
        QVERIFY(waitIdle());
        QVERIFY(window().scene().shading.enabled);
        QVERIFY(window().controller()->contextImage() != flatContext);
        QVERIFY(view()->lastFrame() != flat);
        const PixelRect roi = *window().scene().roi;
        const QImage frame = view()->lastFrame();
        QVERIFY(sameRegion(frame, cpuFrame(window().scene()), roi)); // ROI = the CPU pass
        const QImage context = window().controller()->contextImage();
        QVERIFY(sameRegion(frame, context, {0, 0, frame.width(), roi.y})); // context = the GPU pass
        QVERIFY(sameRegion(frame, context, {0, roi.y + roi.height, frame.width(), frame.height() - roi.y - roi.height}));
        QVERIFY(savedShading().enabled);
        QJsonObject json = window().sceneJson(); // a scene's gradient opacity survives the dock's edits
        QJsonObject block = json["shading"].toObject();
        block["gradient_opacity"] = QJsonArray{QJsonArray{0, 0.5}, QJsonArray{100, 1}};
        json["shading"] = block;
        window().setSceneJson(json);
        QVERIFY(waitIdle());
        specular->setValue(0.5);
        QVERIFY(waitIdle());
        QCOMPARE(window().scene().shading.specular, 0.5);
        QCOMPARE(window().scene().shading.gradientOpacity.size(), size_t(2));
        block["gradient_opacity"] = QJsonArray{};
        block["specular"] = 0.5;
        json["shading"] = block;
        window().setSceneJson(json);
        QVERIFY(waitIdle());
        QCOMPARE(savedShading().specular, 0.5);
        group->setChecked(false); // the suite's setting: off again, with VTK's terms
        specular->setValue(0.2);
        QVERIFY(waitIdle());
        QCOMPARE(view()->lastFrame(), flat);
        QVERIFY(!savedShading().enabled);
    }

    // The Rendering dock's classification combo drives the scene:
    // pre-integrated frames differ, the seam contract holds, and back to
    // post-classified (the default) the frame is the one it was.
    void theClassificationComboDrivesBothPasses() {
        auto* combo = window().findChild<QComboBox*>("classificationCombo");
        QVERIFY(combo);
        QCOMPARE(combo->accessibleName(), QStringLiteral("classificationCombo"));
        QCOMPARE(window().scene().classification, Classification::Post);
        const QImage post = view()->lastFrame();
        const QImage postContext = window().controller()->contextImage();
        combo->setCurrentIndex(combo->findData(int(Classification::Preintegrated)));
        QVERIFY(waitIdle());
        QCOMPARE(window().scene().classification, Classification::Preintegrated);
        QCOMPARE(window().sceneJson()["classification"].toString(), QStringLiteral("preintegrated"));
        QVERIFY(window().controller()->contextImage() != postContext);
        const PixelRect roi = *window().scene().roi;
        const QImage frame = view()->lastFrame();
        QVERIFY(sameRegion(frame, cpuFrame(window().scene()), roi)); // ROI = the CPU pass
        QVERIFY(sameRegion(frame, window().controller()->contextImage(), {0, 0, frame.width(), roi.y}));
        combo->setCurrentIndex(combo->findData(int(Classification::Post)));
        QVERIFY(waitIdle());
        QCOMPARE(view()->lastFrame(), post);
    }

    // The Rendering dock's blend combo makes both passes project (and
    // greys out what a projection ignores); the lens' own combo makes the
    // ROI a MIP of the lens TF over the composite context.
    void theBlendCombosDriveBothPassesAndTheLens() {
        auto* blend = window().findChild<QComboBox*>("blendCombo");
        auto* classification = window().findChild<QComboBox*>("classificationCombo");
        auto* lensBlend = window().findChild<QComboBox*>("lensBlendCombo");
        auto* lensOn = window().findChild<QCheckBox*>("lensEnabledCheckBox");
        QVERIFY(blend && classification && lensBlend && lensOn);
        QCOMPARE(blend->accessibleName(), QStringLiteral("blendCombo"));
        QCOMPARE(lensBlend->accessibleName(), QStringLiteral("lensBlendCombo"));
        const QImage composite = view()->lastFrame();
        const QImage compositeContext = window().controller()->contextImage();
        blend->setCurrentIndex(blend->findData(int(Blend::Mip)));
        QVERIFY(waitIdle());
        QCOMPARE(window().scene().blend, Blend::Mip);
        QCOMPARE(window().sceneJson()["blend"].toString(), QStringLiteral("mip"));
        QVERIFY(!classification->isEnabled());
        QVERIFY(window().controller()->contextImage() != compositeContext);
        const PixelRect roi = *window().scene().roi;
        QVERIFY(sameRegion(view()->lastFrame(), cpuFrame(window().scene()), roi));
        blend->setCurrentIndex(blend->findData(int(Blend::Composite)));
        QVERIFY(waitIdle());
        QVERIFY(classification->isEnabled());
        QCOMPARE(view()->lastFrame(), composite);

        lensBlend->setCurrentIndex(lensBlend->findData(int(Blend::Mip)));
        lensOn->setChecked(true);
        QVERIFY(waitIdle());
        const Scene scene = window().scene();
        QVERIFY(scene.lensTf);
        QCOMPARE(scene.lensBlend, std::optional<Blend>(Blend::Mip));
        Scene mipLens = scene;
        mipLens.blend = Blend::Mip;
        const QImage frame = view()->lastFrame();
        QVERIFY(sameRegion(frame, cpuFrame(mipLens, *scene.lensTf), roi));
        QVERIFY(sameRegion(frame, window().controller()->contextImage(), {0, 0, frame.width(), roi.y}));
        QCOMPARE(window().controller()->contextImage(), compositeContext); // the view stays composite
        lensOn->setChecked(false);
        lensBlend->setCurrentIndex(0);
        QVERIFY(waitIdle());
        QVERIFY(!window().scene().lensBlend);
    }

    // The Cut dock's crop box and clip planes cut both passes: the ROI is
    // the CPU pass's cut frame, the status line says the kept size, and
    // turning the cuts off gives the uncut frame back.
    void theCutDockCutsBothPassesAndTheStatusLine() {
        auto* crop = window().findChild<QGroupBox*>("cropGroup");
        auto* maxX = window().findChild<QDoubleSpinBox*>("cropMaxXSpinBox");
        auto* add = window().findChild<QPushButton*>("addClipPlaneButton");
        auto* planes = window().findChild<QListWidget*>("clipPlaneList");
        auto* status = window().findChild<QLabel*>("cutStatusLabel");
        QVERIFY(crop && maxX && add && planes && status);
        const QImage whole = view()->lastFrame();
        const QImage wholeContext = window().controller()->contextImage();
        const PixelRect roi = *window().scene().roi;
        crop->setChecked(true);
        QVERIFY(waitIdle());
        QCOMPARE(view()->lastFrame(), whole); // the volume's own box cuts nothing
        double b[6];
        window().controller()->volume()->bounds(b);
        maxX->setValue(0.5 * (b[0] + b[1]));
        QVERIFY(waitIdle());
        QVERIFY(window().scene().cuts.crop);
        QCOMPARE(window().scene().cuts.crop->hi.x, maxX->value());
        QVERIFY(status->text().startsWith("cropped to "));
        QVERIFY(window().controller()->contextImage() != wholeContext);
        QVERIFY(view()->lastFrame() != whole);
        QVERIFY(sameRegion(view()->lastFrame(), cpuFrame(window().scene()), roi));
        QCOMPARE(window().sceneJson()["crop"].toArray().size(), 6);
        crop->setChecked(false);
        QVERIFY(waitIdle());
        QVERIFY(status->text().isEmpty());
        QCOMPARE(view()->lastFrame(), whole);

        add->click(); // through the crosshair (the volume's centre), facing the camera
        QVERIFY(waitIdle());
        QCOMPARE(window().scene().cuts.clipPlanes.size(), size_t(1));
        QVERIFY(view()->lastFrame() != whole);
        QVERIFY(sameRegion(view()->lastFrame(), cpuFrame(window().scene()), roi));
        planes->item(0)->setCheckState(Qt::Unchecked);
        QVERIFY(waitIdle());
        QVERIFY(window().scene().cuts.empty());
        QCOMPARE(view()->lastFrame(), whole);
    }

    // The 3-D view's handles: dragging the crop box's +x face handle moves
    // that face, a clip plane's centre handle moves it along its normal,
    // its tip turns it; each in the scene and the picture. The checkbox
    // hides them.
    void theHandlesInTheViewMoveTheCuts() {
        double b[6];
        window().controller()->volume()->bounds(b);
        const Vec3 centre{0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])};
        QJsonObject json = window().sceneJson();
        json["crop"] = QJsonArray{b[0], centre.x, b[2], b[3], b[4], b[5]};
        window().setSceneJson(json);
        QVERIFY(waitIdle());
        const QImage cropped = view()->lastFrame();
        auto handle = [this](CutHandles::Kind kind, int index) {
            const auto handles = view()->cutHandles();
            const auto at = handles ? handles->handlePosition({kind, index}) : std::nullopt;
            return at ? (*at / view()->devicePixelRatioF()).toPoint() : QPoint(-1, -1);
        };
        // The anterior view has the patient's left (+x) on the screen's right.
        const QPoint face = handle(CutHandles::Kind::CropFace, 1);
        QVERIFY(view()->rect().contains(face));
        drag(view(), face, face - QPoint(40, 0));
        QVERIFY(waitIdle());
        QVERIFY2(window().scene().cuts.crop->hi.x < centre.x - 5, qPrintable(QString::number(window().scene().cuts.crop->hi.x)));
        QVERIFY(std::abs(window().scene().cuts.crop->lo.x - b[0]) <= 0.005); // the dock keeps a face to 0.01 mm
        QCOMPARE(window().findChild<QDoubleSpinBox*>("cropMaxXSpinBox")->value(), window().scene().cuts.crop->hi.x);
        QVERIFY(view()->lastFrame() != cropped);

        json = window().sceneJson();
        json.remove("crop");
        json["clip_planes"] = QJsonArray{QJsonObject{{"origin", QJsonArray{centre.x, centre.y, centre.z}},
                                                     {"normal", QJsonArray{1, 0, 0}}}};
        window().setSceneJson(json);
        QVERIFY(waitIdle());
        const QImage clipped = view()->lastFrame();
        const QPoint origin = handle(CutHandles::Kind::PlaneOrigin, 0);
        drag(view(), origin, origin + QPoint(30, 0)); // along the normal, to the patient's left
        QVERIFY(waitIdle());
        const CutPlane moved = window().scene().cuts.clipPlanes.at(0);
        QVERIFY2(moved.origin.x > centre.x + 5, qPrintable(QString::number(moved.origin.x)));
        QVERIFY(std::abs(moved.origin.y - centre.y) < 1e-9 && std::abs(moved.origin.z - centre.z) < 1e-9);
        QCOMPARE(moved.normal, (Vec3{1, 0, 0}));
        QVERIFY(view()->lastFrame() != clipped);
        const QPoint tip = handle(CutHandles::Kind::PlaneTip, 0);
        QVERIFY(tip.x() > handle(CutHandles::Kind::PlaneOrigin, 0).x() + 40);
        const int arm = tip.x() - handle(CutHandles::Kind::PlaneOrigin, 0).x();
        drag(view(), tip, tip - QPoint(arm, arm)); // up the screen: toward the patient's head
        QVERIFY(waitIdle());
        const Vec3 turned = normalized(window().scene().cuts.clipPlanes.at(0).normal);
        QVERIFY2(turned.z > 0.8, qPrintable(QStringLiteral("%1 %2 %3").arg(turned.x).arg(turned.y).arg(turned.z)));
        auto* shown = window().findChild<QCheckBox*>("cutHandlesCheckBox");
        QVERIFY(shown && shown->isChecked());
        QCOMPARE(shown->accessibleName(), QStringLiteral("cutHandlesCheckBox"));
        shown->setChecked(false);
        QVERIFY(!view()->cutHandles());
        shown->setChecked(true);
        json = window().sceneJson();
        json.remove("clip_planes");
        window().setSceneJson(json);
        QVERIFY(waitIdle());
        QVERIFY(!view()->cutHandles());
    }

    // Refinement on and the camera still: the whole view becomes full
    // resolution, bit for bit the CPU-only frame of the same scene.
    void refinementEndsOnTheCpuOnlyFrame() {
        auto* refine = window().findChild<QCheckBox*>("progressiveRefinementCheckBox");
        QVERIFY(refine && !refine->isChecked() && refine->isEnabled());
        QCOMPARE(refine->accessibleName(), QStringLiteral("progressiveRefinementCheckBox"));
        refine->click();
        QVERIFY(waitIdle());
        QVERIFY(window().controller()->refinementTilesRendered() > 0);
        const FullResolutionCache& cache = window().controller()->cache();
        QCOMPARE(cache.heldPixels(), int64_t(cache.width()) * cache.height());
        QCOMPARE(view()->lastFrame().convertToFormat(QImage::Format_RGBA8888),
                 cpuFrame(window().scene()).convertToFormat(QImage::Format_RGBA8888));
        refine->click(); // the setting is the suite's: off again
    }

    // A context volume that cannot be built (here: no memory for it) is
    // reported in the window, which keeps running.
    void aContextBuildThatFailsShowsAnError() {
        setMemoryLimitBytes(4096);
        QJsonObject json = window().sceneJson();
        json["vram_budget_mib"] = 0.05;
        window().setSceneJson(json);
        QTRY_VERIFY_WITH_TIMEOUT(window().lastError().contains("context volume"), Timeout);
        setMemoryLimitBytes(0);
        qInfo("%s", qPrintable(window().lastError()));
        QVERIFY(waitIdle());
        json["vram_budget_mib"] = 0.2; // a new budget builds again
        window().setSceneJson(json);
        QTRY_VERIFY_WITH_TIMEOUT(window().controller()->contextScale().has_value(), Timeout);
    }

    // A volume beyond the budget is built into the volume cache by the first
    // `fovea render` and mapped from it by the second; every mode draws the
    // same bytes as from memory.
    void theVolumeCacheGivesTheInMemoryFrame_data() {
        QTest::addColumn<QByteArray>("keys");
        QTest::newRow("cpu") << QByteArray(R"("mode": "cpu")");
        QTest::newRow("gpu") << QByteArray(R"("mode": "gpu")");
        QTest::newRow("hybrid") << QByteArray(R"("mode": "hybrid", "vram_budget_mib": 0.1, "roi": [30, 20, 40, 24])");
        QTest::newRow("lens") << QByteArray(R"("mode": "hybrid", "vram_budget_mib": 0.1, "roi": [30, 20, 40, 24],
            "lens_tf": {"window": {"level": 300, "width": 900}})");
        QTest::newRow("oversampling") << QByteArray(R"("mode": "hybrid", "vram_budget_mib": 0.1,
            "roi": [30, 20, 40, 24], "oversampling": {"rays_per_pixel": 4, "step_factor": 1})");
    }
    void theVolumeCacheGivesTheInMemoryFrame() {
        QFETCH(QByteArray, keys);
        QTemporaryDir dir;
        const QByteArray cacheHome = qgetenv("XDG_CACHE_HOME");
        qputenv("XDG_CACHE_HOME", dir.filePath("cache").toLocal8Bit()); // the children's cache
        struct Restore {
            QByteArray value;
            ~Restore() {
                if (value.isEmpty())
                    qunsetenv("XDG_CACHE_HOME");
                else
                    qputenv("XDG_CACHE_HOME", value);
            }
        } restore{cacheHome};
        keys = R"("volume": "phantom:tiny", "viewport": [96, 64], )" + keys;
        const QString inMemory = test::writeFile(QDir(dir.path()), "memory.json", "{" + keys + "}");
        const QString cached =
            test::writeFile(QDir(dir.path()), "cached.json", "{" + keys + R"(, "memory_budget_mib": 0.25})");
        const QString reference = dir.filePath("memory.png");
        const test::ProcessRun first = test::runFovea({"render", inMemory, "--out", reference});
        QVERIFY2(first.code == 0, first.err.constData());
        for (const char* use : {"built", "reused"}) {
            const QString png = dir.filePath(QString("%1.png").arg(use));
            const test::ProcessRun r = test::runFovea({"render", cached, "--out", png, "--json"});
            QVERIFY2(r.code == 0, r.err.constData());
            const QJsonObject o = QJsonDocument::fromJson(r.out).object();
            QCOMPARE(o["voxels_on_disk"].toBool(), true);
            QCOMPARE(o["volume_cache"].toString(), QString(use));
            QCOMPARE(QImage(png), QImage(reference));
        }
        QCOMPARE(QDir(dir.filePath("cache/Fovea/fovea/volumes")).entryList({"*.fvb"}, QDir::Files).size(), 1);
    }
};

int main(int argc, char** argv) {
    setDefaultSurfaceFormat();
    QApplication app(argc, argv);
    TestHybridWorkstation test;
    return QTest::qExec(&test, argc, argv);
}
#include "tst_hybridworkstation.moc"
