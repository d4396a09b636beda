// The "3D + slices" layout in the real MainWindow under Xvfb, on
// phantom:cenovix: a click on the spine in the 3-D view puts the crosshair
// inside it and all three slice views on it, the ruler measures the spine
// across, the wheel pages, the ROI can follow the crosshair.
#include "GuardedApplication.h"
#include "MainWindow.h"
#include "Phantom.h"
#include "SliceView.h"
#include "ViewArea.h"
#include "VolumePicker.h"
#include "VolumeView.h"
#include "ImageCheck.h"
#include "WorkstationCheck.h"

#include <QAction>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QGroupBox>
#include <QJsonArray>
#include <QMenu>
#include <QMouseEvent>
#include <QPushButton>
#include <QSettings>
#include <QSignalSpy>
#include <QTest>
#include <QToolButton>
#include <array>
#include <cmath>

using namespace fovea;

namespace {

constexpr double SpineRadiusMm = 18.0; // DESIGN.md's phantom
constexpr double SpineZMm = 15.0;      // between two discs, below the ribs

// The phantom's spine axis at height z (mm from the volume's centre).
Vec3 spineCentre(const Volume& v, double zMm) {
    const Dims d = v.dims();
    const Vec3 centre =
        v.indexToWorld({0.5 * double(d.x - 1), 0.5 * double(d.y - 1), 0.5 * double(d.z - 1)});
    const double bodyB = 0.35 * double(d.y - 1) * v.spacing.y;
    return centre + Vec3{0, 0.62 * bodyB, zMm};
}

double huAt(const Volume& v, Vec3 p) {
    const Vec3 ijk = v.worldToIndex(p);
    return v.valueMap.toValue(v.at(std::llround(ijk.x), std::llround(ijk.y), std::llround(ijk.z)));
}

void sendMouse(QWidget* w, QEvent::Type type, QPointF pos, Qt::KeyboardModifiers modifiers) {
    const Qt::MouseButtons buttons =
        type == QEvent::MouseButtonRelease ? Qt::NoButton : Qt::LeftButton;
    QMouseEvent event(type, pos, w->mapToGlobal(pos), Qt::LeftButton, buttons, modifiers);
    QCoreApplication::sendEvent(w, &event);
}

// A drag with `button` at sub-pixel positions.
void buttonDrag(QWidget* w, Qt::MouseButton button, QPointF from, QPointF to) {
    auto send = [&](QEvent::Type type, QPointF pos) {
        QMouseEvent event(type, pos, w->mapToGlobal(pos), button,
                          type == QEvent::MouseButtonRelease ? Qt::NoButton : Qt::MouseButtons(button), Qt::NoModifier);
        QCoreApplication::sendEvent(w, &event);
    };
    send(QEvent::MouseButtonPress, from);
    send(QEvent::MouseMove, 0.5 * (from + to));
    send(QEvent::MouseMove, to);
    send(QEvent::MouseButtonRelease, to);
}

// A left drag at sub-pixel positions (QTest's mouse functions take whole pixels).
void drag(QWidget* w, QPointF from, QPointF to, Qt::KeyboardModifiers modifiers) {
    sendMouse(w, QEvent::MouseButtonPress, from, modifiers);
    sendMouse(w, QEvent::MouseMove, 0.5 * (from + to), modifiers);
    sendMouse(w, QEvent::MouseMove, to, modifiers);
    sendMouse(w, QEvent::MouseButtonRelease, to, modifiers);
}

// Where a row of the slice image crosses `threshold` going out from x0
// (device pixels), linearly between the two pixels either side.
double edgeAlongRow(const QImage& grey, int y, double x0, int direction, int threshold) {
    int x = int(x0);
    while (x + direction >= 0 && x + direction < grey.width() &&
           grey.constScanLine(y)[x + direction] >= threshold)
        x += direction;
    const double inside = grey.constScanLine(y)[x], outside = grey.constScanLine(y)[x + direction];
    return x + 0.5 + direction * (inside - threshold) / std::max(inside - outside, 1.0);
}

} // namespace

class TestSliceViews : public QObject {
    Q_OBJECT
    std::unique_ptr<MainWindow> m_window;

    MainWindow& window() { return *m_window; }
    SliceView* slice(SliceOrientation o) { return window().viewArea()->sliceView(o); }
    const Volume& volume() { return *window().controller()->volume(); }

  private slots:
    void initTestCase() {
        QCoreApplication::setOrganizationName("FoveaTests");
        QSettings().clear();
        test::setProgressiveRefinement(false);
        m_window = std::make_unique<MainWindow>();
        window().resize(1500, 1000);
        window().findChild<QAction*>("sliceLayoutAction")->setChecked(true);
        window().show();
        QVERIFY(QTest::qWaitForWindowExposed(m_window.get()));
        QSignalSpy loaded(m_window.get(), &MainWindow::volumeLoaded);
        window().openVolume("phantom:cenovix");
        QVERIFY(loaded.wait(test::WorkstationTimeout));
        QVERIFY(test::waitIdle(window()));
    }

    void theLayoutShowsThreeSliceViewsBesideTheView() {
        QVERIFY(window().viewArea()->sliceLayout());
        for (SliceOrientation o : AllSliceOrientations) {
            QVERIFY(slice(o)->isVisible());
            QCOMPARE(slice(o)->objectName(),
                     QString::fromLatin1(sliceOrientationName(o)) + "SliceView");
            QCOMPARE(slice(o)->accessibleName(), slice(o)->objectName());
        }
        const QSize view = window().view()->size(), axial = slice(SliceOrientation::Axial)->size();
        QVERIFY(std::abs(view.width() - axial.width()) <= 4 &&
                std::abs(view.height() - axial.height()) <= 4);
        QCOMPARE(slice(SliceOrientation::Axial)->edgeLetter(Qt::LeftEdge), QString("R"));
        QCOMPARE(slice(SliceOrientation::Axial)->edgeLetter(Qt::TopEdge), QString("A"));
        QCOMPARE(slice(SliceOrientation::Coronal)->edgeLetter(Qt::TopEdge), QString("S"));
        QCOMPARE(slice(SliceOrientation::Sagittal)->edgeLetter(Qt::RightEdge), QString("P"));
        // The crosshair starts at the volume's centre, every view on its slice.
        QCOMPARE(slice(SliceOrientation::Axial)->sliceIndex(), volume().dims().z / 2);
        QCOMPARE(slice(SliceOrientation::Sagittal)->sliceIndex(), volume().dims().x / 2);
    }

    // Seen from behind through a bone TF, the first thing a ray through the
    // spine's axis meets is the spine's cortex: the crosshair goes there,
    // and each slice view shows it, bright, under its crosshair.
    void aClickOnTheSpinePutsTheCrosshairInIt() {
        QJsonObject json = window().sceneJson();
        QJsonObject bone;
        bone["opacity"] =
            QJsonArray{QJsonArray{150, 0}, QJsonArray{400, 0.6}, QJsonArray{1000, 0.9}};
        bone["color"] = QJsonArray{QJsonArray{150, 0.8, 0.3, 0.2}, QJsonArray{1000, 1, 1, 0.9}};
        json["tf"] = bone;
        window().setSceneJson(json);
        QVERIFY(!window().scene().tf.windowLevel());
        window().showStandardView(StandardView::Posterior);
        QVERIFY(test::waitIdle(window()));

        const Scene& scene = window().scene();
        const Vec3 spine = spineCentre(volume(), SpineZMm);
        const auto at =
            ViewRays(*scene.camera, scene.viewportWidth, scene.viewportHeight).project(spine);
        QVERIFY(at);
        QSignalSpy picked(window().picker(), &VolumePicker::picked);
        const double dpr = window().view()->devicePixelRatioF();
        QTest::mouseClick(window().view(), Qt::LeftButton, {},
                          QPoint(int((*at)[0] / dpr), int((*at)[1] / dpr)));
        QVERIFY(picked.wait(test::WorkstationTimeout));

        const Vec3 p = window().viewArea()->crosshair();
        QVERIFY2(huAt(volume(), p) > 150,
                 qPrintable(QString("%1 HU at the crosshair").arg(huAt(volume(), p))));
        const double fromAxis = std::hypot(p.x - spine.x, p.y - spine.y);
        QVERIFY2(fromAxis <= SpineRadiusMm,
                 qPrintable(QString("%1 mm from the spine's axis").arg(fromAxis)));
        QVERIFY(std::abs(p.z - spine.z) < 2.0);
        // A posterior ray meets the spine's back: in the cortical shell, behind the axis.
        QVERIFY(p.y > spine.y);

        for (SliceOrientation o : AllSliceOrientations) {
            SliceView* view = slice(o);
            QCOMPARE(view->sliceIndex(),
                     int64_t(std::llround(volume().worldToIndex(p)[view->axes().normal])));
            const QPointF c = view->widgetPosition(p);
            QVERIFY(QRectF(view->rect()).contains(c));
            view->grab(); // paints now, even where the window reaches past the screen
            const QImage image = view->sliceImage();
            // The crosshair sits on the cortex's back edge, between pixels:
            // the brightest of the pixels around it.
            const QPoint px = (c * image.devicePixelRatio()).toPoint();
            int brightest = 0;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    brightest = std::max(brightest, qGray(image.pixel(px + QPoint(dx, dy))));
            QVERIFY2(brightest >= 200, qPrintable(QString("%1: grey %2 under the crosshair")
                                                      .arg(sliceOrientationName(o))
                                                      .arg(brightest)));
        }
        QVERIFY(window().view()->crosshairMarker());
    }

    // Across the spine through its axis the ruler, dragged between the
    // edges the axial slice shows, reads 36 mm within a voxel.
    void theRulerMeasuresTheSpineWithinAVoxel() {
        SliceView* axial = slice(SliceOrientation::Axial);
        window().viewArea()->setCrosshair(spineCentre(volume(), SpineZMm));
        axial->setNavigation({2.0, 0, 0}); // a screen pixel finer than a voxel, as one measures
        axial->grab();
        const QImage image = axial->sliceImage();
        const double dpr = image.devicePixelRatio();
        const QPointF centre = axial->widgetPosition(spineCentre(volume(), SpineZMm)) * dpr;
        // Soft tissue (40 HU) is grey 120 in the 50 / 350 window, bone white: cut halfway.
        const int threshold = 190;
        const int row = int(centre.y());
        const double left = edgeAlongRow(image, row, centre.x(), -1, threshold);
        const double right = edgeAlongRow(image, row, centre.x(), +1, threshold);
        QSignalSpy changed(axial, &SliceView::rulerChanged);
        drag(axial, QPointF(left, row + 0.5) / dpr, QPointF(right, row + 0.5) / dpr,
             Qt::ShiftModifier);
        QVERIFY(changed.count() >= 1);
        const auto mm = axial->rulerMm();
        QVERIFY(mm);
        const double voxel = volume().spacing.x;
        QVERIFY2(std::abs(*mm - 2 * SpineRadiusMm) <= voxel,
                 qPrintable(QString("the ruler reads %1 mm").arg(*mm)));
        QCOMPARE(axial->rulerText(), QString("%1 mm").arg(*mm, 0, 'f', 1));
        axial->setNavigation({});
        QTest::keyClick(axial, Qt::Key_Escape);
        QVERIFY(!axial->rulerMm());
    }

    // The wheel pages one slice at a time and the other views follow.
    void theWheelPagesSlices() {
        SliceView* axial = slice(SliceOrientation::Axial);
        SliceView* coronal = slice(SliceOrientation::Coronal);
        const int64_t before = axial->sliceIndex();
        const double lineBefore = coronal->widgetPosition(window().viewArea()->crosshair()).y();
        QWheelEvent up(QPointF(20, 20), axial->mapToGlobal(QPointF(20, 20)), {}, QPoint(0, 120),
                       Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
        QCoreApplication::sendEvent(axial, &up);
        QCOMPARE(axial->sliceIndex(), before + 1);
        const double lineAfter = coronal->widgetPosition(window().viewArea()->crosshair()).y();
        QVERIFY(lineAfter < lineBefore); // superior is up in the coronal view
        QTest::keyClick(axial, Qt::Key_PageDown);
        QCOMPARE(axial->sliceIndex(), before);
    }

    // With a crop box, each slice view outlines it; a left drag on an edge
    // moves that face (not the crosshair), in the Cut dock and the 3-D view.
    void draggingACropEdgeMovesItsFace() {
        SliceView* axial = slice(SliceOrientation::Axial);
        double b[6];
        volume().bounds(b);
        window().viewArea()->setCrosshair({0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])});
        auto* crop = window().findChild<QGroupBox*>("cropGroup");
        QVERIFY(crop);
        crop->setChecked(true); // the volume's box
        QVERIFY(test::waitIdle(window()));
        const QImage whole = window().view()->lastFrame();
        const Vec3 crosshair = window().viewArea()->crosshair();
        Vec3 onEdge = crosshair;
        onEdge.x = b[1]; // patient left: the screen's right in the radiological layout
        const QPointF edge = axial->widgetPosition(onEdge);
        QVERIFY(edge.x() > axial->widgetPosition(crosshair).x());
        const QPointF to = edge - QPointF(0.25 * (edge.x() - axial->widgetPosition(crosshair).x()), 0);
        drag(axial, edge, to, Qt::NoModifier);
        QVERIFY(test::waitIdle(window()));
        const auto box = window().scene().cuts.crop;
        QVERIFY(box);
        QVERIFY2(std::abs(box->hi.x - axial->pointAt(to).x) < 0.006, qPrintable(QString::number(box->hi.x))); // the dock's 0.01 mm
        QVERIFY2(std::abs(box->lo.x - b[0]) <= 0.005, qPrintable(QString::number(box->lo.x))); // the dock keeps it to 0.01 mm
        QVERIFY(norm(window().viewArea()->crosshair() - crosshair) < 1e-9);
        QVERIFY(window().view()->lastFrame() != whole);
        crop->setChecked(false);
        QVERIFY(test::waitIdle(window()));
        // The CPU pass's ROI to the byte; the GL pass's cut variant, a box
        // just outside the volume (the dock's 0.01 mm), within float rounding.
        QVERIFY(test::sameRegion(window().view()->lastFrame(), whole, *window().scene().roi));
        QVERIFY(test::psnr(window().view()->lastFrame(), whole) >= 60);
    }

    // Ctrl + wheel zooms about the cursor (the point under it stays), a
    // middle drag pans (the slice follows the mouse), a double click fits
    // the slice again; the crosshair stays where it was in the patient.
    void zoomPanAndResetMoveOnlyTheView() {
        SliceView* axial = slice(SliceOrientation::Axial);
        const QPointF cursor(0.3 * axial->width(), 0.6 * axial->height());
        const Vec3 under = axial->pointAt(cursor);
        const Vec3 crosshair = window().viewArea()->crosshair();
        const double mmBefore = norm(axial->pointAt(cursor + QPointF(10, 0)) - under);
        const int64_t sliceShown = axial->sliceIndex();
        QWheelEvent in(cursor, axial->mapToGlobal(cursor), {}, QPoint(0, 240), Qt::NoButton, Qt::ControlModifier,
                       Qt::NoScrollPhase, false);
        QCoreApplication::sendEvent(axial, &in);
        QCOMPARE(axial->navigation().zoom, 1.25 * 1.25);
        QVERIFY(norm(axial->pointAt(cursor) - under) < 1e-6);
        QVERIFY(std::abs(norm(axial->pointAt(cursor + QPointF(10, 0)) - axial->pointAt(cursor)) - mmBefore / 1.5625) < 1e-6);
        QCOMPARE(axial->sliceIndex(), sliceShown); // Ctrl + wheel pages nothing
        const Vec3 before = axial->pointAt(cursor);
        buttonDrag(axial, Qt::MiddleButton, cursor, cursor + QPointF(40, -25));
        QVERIFY(norm(axial->pointAt(cursor + QPointF(40, -25)) - before) < 1e-6);
        QVERIFY(norm(window().viewArea()->crosshair() - crosshair) < 1e-9);
        QTest::mouseDClick(axial, Qt::LeftButton, Qt::NoModifier, QPoint(5, 5));
        QCOMPARE(axial->navigation(), SliceNavigation{});
        window().viewArea()->setCrosshair(crosshair);
    }

    // A right drag windows the slices, all three alike, as Horos: across is
    // the width, down raises the level; the 3-D TF and the W/L dock keep theirs.
    void aRightDragWindowsOnlyTheSlices() {
        SliceView* axial = slice(SliceOrientation::Axial);
        QVERIFY(test::waitIdle(window()));
        const TransferFunction tf = window().scene().tf;
        auto* level = window().findChild<QDoubleSpinBox*>("levelSpinBox");
        QVERIFY(level);
        const double dockLevel = level->value();
        const WindowLevel w0 = axial->window();
        const Vec3 crosshair = window().viewArea()->crosshair();
        axial->grab();
        const QImage before = axial->sliceImage().copy();
        const QPointF at(0.5 * axial->width(), 0.5 * axial->height());
        buttonDrag(axial, Qt::RightButton, at, at + QPointF(64, 32));
        const WindowLevel w = axial->window();
        const double perPixel = std::max(0.5, w0.width / 256.0);
        QCOMPARE(w.width, w0.width + 64 * perPixel);
        QCOMPARE(w.level, w0.level + 32 * perPixel);
        for (SliceOrientation o : AllSliceOrientations)
            QCOMPARE(slice(o)->window(), w);
        QTRY_VERIFY_WITH_TIMEOUT(axial->sliceImage() != before, test::WorkstationTimeout);
        QVERIFY(test::waitIdle(window()));
        QCOMPARE(window().scene().tf, tf);
        QCOMPARE(level->value(), dockLevel);
        QVERIFY(norm(window().viewArea()->crosshair() - crosshair) < 1e-9); // no left-button move
        window().viewArea()->setWindow(w0);
    }

    // Each slice view's own slab controls make it a thick slice: a 10 mm
    // MIP is brighter than the plane nowhere darker, a MinIP darker, and
    // back at 0 mm the plane returns; the caption says what is shown.
    void theSlabControlsMakeAThickSlice() {
        SliceView* axial = slice(SliceOrientation::Axial);
        auto* thickness = axial->findChild<QDoubleSpinBox*>("slabThicknessSpinBox");
        auto* mode = axial->findChild<QComboBox*>("slabModeCombo");
        QVERIFY(thickness && mode);
        QCOMPARE(thickness->accessibleName(), QStringLiteral("slabThicknessSpinBox"));
        QCOMPARE(mode->accessibleName(), QStringLiteral("slabModeCombo"));
        for (SliceOrientation o : AllSliceOrientations) // every view has its own
            QVERIFY(slice(o)->findChild<QDoubleSpinBox*>("slabThicknessSpinBox") != thickness || o == SliceOrientation::Axial);
        QVERIFY(test::waitIdle(window()));
        axial->grab();
        const QImage plane = axial->sliceImage().copy();
        const int64_t sliceShown = axial->sliceIndex();
        thickness->setValue(10);
        QCOMPARE(axial->slab().thicknessMm, 10.0);
        QCOMPARE(axial->slab().mode, Blend::Mip);
        QTRY_VERIFY_WITH_TIMEOUT(axial->sliceImage() != plane, test::WorkstationTimeout);
        const QImage mip = axial->sliceImage().copy();
        mode->setCurrentIndex(mode->findData(int(Blend::MinIp)));
        QTRY_VERIFY_WITH_TIMEOUT(axial->sliceImage() != mip, test::WorkstationTimeout);
        const QImage minip = axial->sliceImage().copy();
        QCOMPARE(mip.size(), plane.size());
        QCOMPARE(axial->sliceIndex(), sliceShown);
        int brighter = 0, darker = 0;
        for (int y = 0; y < plane.height(); ++y)
            for (int x = 0; x < plane.width(); ++x) {
                const int p = plane.constScanLine(y)[x];
                QVERIFY(mip.constScanLine(y)[x] >= p && minip.constScanLine(y)[x] <= p);
                brighter += mip.constScanLine(y)[x] > p;
                darker += minip.constScanLine(y)[x] < p;
            }
        QVERIFY2(brighter > 1000 && darker > 1000, qPrintable(QString("%1 brighter, %2 darker of %3").arg(brighter).arg(darker).arg(plane.width() * plane.height())));
        thickness->setValue(0);
        QTRY_VERIFY_WITH_TIMEOUT(axial->sliceImage() != minip, test::WorkstationTimeout);
        const QImage again = axial->sliceImage();
        int differ = 0;
        for (int y = 0; y < plane.height(); ++y)
            for (int x = 0; x < plane.width(); ++x)
                differ += again.constScanLine(y)[x] != plane.constScanLine(y)[x];
        QVERIFY2(differ == 0, qPrintable(QString("%1 pixels differ, slab %2").arg(differ).arg(axial->slab().thicknessMm)));
        mode->setCurrentIndex(mode->findData(int(Blend::Mip)));
    }

    // A slice view's Clip menu puts a clip plane in the slice shown, keeping
    // the side it names, and the 3-D view is cut there.
    void clipHereCutsTheViewAtTheSlice() {
        SliceView* axial = slice(SliceOrientation::Axial);
        auto* button = axial->findChild<QToolButton*>("clipHereButton");
        auto* keepSuperior = axial->findChild<QAction*>("clipKeepAlongNormalAction");
        QVERIFY(button && keepSuperior && button->menu());
        QCOMPARE(button->accessibleName(), QStringLiteral("clipHereButton"));
        QVERIFY(test::waitIdle(window()));
        const QImage whole = window().view()->lastFrame();
        emit button->menu()->aboutToShow();
        QCOMPARE(keepSuperior->text(), QStringLiteral("Clip here, keep S"));
        keepSuperior->trigger();
        QVERIFY(test::waitIdle(window()));
        const Cuts cuts = window().scene().cuts;
        QCOMPARE(cuts.clipPlanes.size(), size_t(1));
        QCOMPARE(cuts.clipPlanes[0].normal, (Vec3{0, 0, 1}));
        // In the plane of the slice shown: its index along z.
        const double z = (cuts.clipPlanes[0].origin.z - volume().origin.z) / volume().spacing.z;
        QVERIFY2(std::abs(z - double(axial->sliceIndex())) < 1e-6, qPrintable(QString::number(z)));
        QVERIFY(window().view()->lastFrame() != whole);
        window().findChild<QPushButton*>("removeClipPlaneButton")->click();
        QVERIFY(test::waitIdle(window()));
        QVERIFY(window().scene().cuts.empty());
    }

    // A left drag on a handle of the axial view's horizontal line turns the
    // coronal and sagittal planes 30 degrees about the axial normal: the
    // handle follows the pointer, the axial view keeps its picture to the
    // byte, the other two show oblique planes (superior still up), the clip
    // menu cuts along the oblique plane; the Axes button brings back the
    // index planes' bytes.
    void draggingAHandleTiltsTheOtherPlanes() {
        SliceView* axial = slice(SliceOrientation::Axial);
        SliceView* coronal = slice(SliceOrientation::Coronal);
        SliceView* sagittal = slice(SliceOrientation::Sagittal);
        window().viewArea()->setCrosshair(spineCentre(volume(), 0));
        std::array<QImage, 3> before;
        for (SliceOrientation o : AllSliceOrientations) {
            slice(o)->grab(); // paints now, through paintEvent
            before[size_t(o)] = slice(o)->sliceImage().copy();
        }
        const QPointF centre = axial->widgetPosition(window().viewArea()->crosshair());
        const QPointF handle = axial->rotationHandles().at(0);
        QVERIFY(std::abs(handle.y() - centre.y()) < 0.5); // on the horizontal line, as untilted
        const double turn = 30.0 * 3.14159265358979323846 / 180.0;
        const QPointF arm = handle - centre;
        const QPointF to = centre + QPointF(arm.x() * std::cos(turn) - arm.y() * std::sin(turn),
                                            arm.x() * std::sin(turn) + arm.y() * std::cos(turn));
        buttonDrag(axial, Qt::LeftButton, handle, to);
        QVERIFY(QLineF(axial->rotationHandles().at(0), to).length() < 1.0);
        QVERIFY(!axial->oblique() && coronal->oblique() && sagittal->oblique());
        for (SliceOrientation o : AllSliceOrientations)
            slice(o)->grab();
        QVERIFY(coronal->sliceImage() != before[size_t(SliceOrientation::Coronal)]);
        QVERIFY(sagittal->sliceImage() != before[size_t(SliceOrientation::Sagittal)]);
        QCOMPARE(axial->sliceImage(), before[size_t(SliceOrientation::Axial)]);
        QCOMPARE(coronal->edgeLetter(Qt::TopEdge), QStringLiteral("S"));
        QVERIFY(coronal->edgeLetter(Qt::RightEdge).size() == 2); // left and anterior or posterior
        QVERIFY(std::abs(dot(coronal->plane().normal, Vec3{0, 0, 1})) < 1e-12);
        QVERIFY(std::abs(std::abs(dot(coronal->plane().normal, Vec3{0, 1, 0})) - std::cos(turn)) < 0.01);
        // A crop box shows as its section on the oblique plane: corners that lie in the box's faces.
        double b[6];
        volume().bounds(b);
        const CropBox box{{b[0] + 20, b[2] + 30, b[4] + 10}, {b[1] - 20, b[3] - 10, b[5] - 25}};
        window().viewArea()->setCropBox(box);
        const QPolygonF section = coronal->cropOutline();
        QVERIFY2(section.size() >= 4, qPrintable(QString::number(section.size())));
        for (QPointF corner : section) {
            const Vec3 p = coronal->pointAt(corner);
            double offFaces = 1e9;
            for (int a = 0; a < 3; ++a) {
                QVERIFY(p[a] >= box.lo[a] - 0.01 && p[a] <= box.hi[a] + 0.01);
                offFaces = std::min({offFaces, std::abs(p[a] - box.lo[a]), std::abs(p[a] - box.hi[a])});
            }
            QVERIFY(offFaces < 0.01);
        }
        QCOMPARE(axial->cropOutline().size(), 4); // the acquired plane's rectangle
        window().viewArea()->setCropBox(std::nullopt);
        auto* clip = coronal->findChild<QAction*>("clipKeepAlongNormalAction");
        clip->trigger();
        QVERIFY(test::waitIdle(window()));
        QCOMPARE(window().scene().cuts.clipPlanes.size(), size_t(1));
        QVERIFY(norm(window().scene().cuts.clipPlanes[0].normal - coronal->plane().normal) < 1e-9);
        window().findChild<QPushButton*>("removeClipPlaneButton")->click();
        auto* axes = coronal->findChild<QToolButton*>("resetPlanesButton");
        QVERIFY(axes && axes->isEnabled());
        QCOMPARE(axes->accessibleName(), QStringLiteral("resetPlanesButton"));
        axes->click();
        QVERIFY(!coronal->oblique() && !sagittal->oblique() && !axes->isEnabled());
        for (SliceOrientation o : AllSliceOrientations) { // 0 degrees: the index planes to the byte
            slice(o)->grab();
            QCOMPARE(slice(o)->sliceImage(), before[size_t(o)]);
        }
        QVERIFY(test::waitIdle(window()));
    }

    // With "ROI Follows Crosshair" the lens centres on the crosshair's projection.
    void theRoiFollowsTheCrosshair() {
        window().findChild<QAction*>("roiFollowsCrosshairAction")->setChecked(true);
        const Vec3 p = spineCentre(volume(), -40);
        window().viewArea()->setCrosshair(p);
        const Scene& scene = window().scene();
        const auto at =
            ViewRays(*scene.camera, scene.viewportWidth, scene.viewportHeight).project(p);
        QVERIFY(at && scene.roi);
        QVERIFY(std::abs(scene.roi->x + 0.5 * scene.roi->width - (*at)[0]) <= 1.0);
        QVERIFY(std::abs(scene.roi->y + 0.5 * scene.roi->height - (*at)[1]) <= 1.0);
        window().findChild<QAction*>("roiFollowsCrosshairAction")->setChecked(false);
    }

    void cleanupTestCase() { m_window.reset(); }
};

int main(int argc, char** argv) {
    setDefaultSurfaceFormat();
    GuardedApplication app(argc, argv);
    TestSliceViews test;
    return QTest::qExec(&test, argc, argv);
}
#include "tst_sliceviews.moc"
