// The cut dock: the crop box's faces, Reset, the clip planes' list (on/off,
// flip, remove, position along the normal), setters that do not emit.
#include "CropOutline.h"
#include "CutDock.h"
#include "CutHandles.h"

#include <QApplication>
#include <QDoubleSpinBox>
#include <QGroupBox>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QSignalSpy>
#include <QTest>

#include <cmath>

Q_DECLARE_METATYPE(fovea::Cuts)

namespace QTest {
template <> inline char* toString(const std::optional<fovea::CutHandles::Grab>& g) {
    return qstrdup(g ? qPrintable(QStringLiteral("grab %1 %2").arg(int(g->kind)).arg(g->index)) : "none");
}
} // namespace QTest

using namespace fovea;

namespace {

template <typename W> W* child(QWidget& dock, const QString& name) {
    W* w = dock.findChild<W*>(name);
    if (!w)
        qFatal("no %s in the dock", qPrintable(name));
    return w;
}

const CropBox Bounds{{-50, -40, 0}, {50, 40, 200}};

} // namespace

class TestCutDock : public QObject {
    Q_OBJECT
  private slots:
    void theCropBoxFollowsItsFaces() {
        CutDock dock;
        dock.setVolumeBounds(Bounds);
        QSignalSpy spy(&dock, &CutDock::cutsChanged);
        QVERIFY(!dock.cuts().crop);
        child<QGroupBox>(dock, "cropGroup")->setChecked(true);
        QCOMPARE(spy.count(), 1);
        QCOMPARE(dock.cuts().crop, std::optional(Bounds)); // it starts as the volume's box
        auto* maxX = child<QDoubleSpinBox>(dock, "cropMaxXSpinBox");
        QCOMPARE(maxX->accessibleName(), QStringLiteral("cropMaxXSpinBox"));
        maxX->setValue(10);
        QCOMPARE(dock.cuts().crop->hi.x, 10.0);
        QCOMPARE(dock.croppedSizeText(), QStringLiteral("cropped to 60.0 × 80.0 × 200.0 mm"));
        QCOMPARE(child<QLabel>(dock, "cropSizeLabel")->text(), dock.croppedSizeText());
        // A face past its opposite pushes it along: the box never inverts.
        child<QDoubleSpinBox>(dock, "cropMinXSpinBox")->setValue(30);
        QCOMPARE(dock.cuts().crop->lo.x, 30.0);
        QCOMPARE(dock.cuts().crop->hi.x, 30.0);
        child<QPushButton>(dock, "cropResetButton")->click();
        QCOMPARE(dock.cuts().crop, std::optional(Bounds));
        QCOMPARE(qvariant_cast<Cuts>(spy.last().at(0)), dock.cuts());
        child<QGroupBox>(dock, "cropGroup")->setChecked(false);
        QVERIFY(dock.cuts().empty() && dock.croppedSizeText().isEmpty());
    }

    void clipPlanesTurnFlipMoveAndGo() {
        CutDock dock;
        dock.setVolumeBounds(Bounds);
        QSignalSpy spy(&dock, &CutDock::cutsChanged);
        const CutPlane plane{{0, 0, 120}, {0, 0, 1}};
        dock.addClipPlane(plane);
        QCOMPARE(spy.count(), 1);
        QCOMPARE(dock.cuts().clipPlanes, std::vector<CutPlane>{plane});
        auto* list = child<QListWidget>(dock, "clipPlaneList");
        QCOMPARE(list->count(), 1);
        QCOMPARE(list->currentRow(), 0);
        // Its position: 20 mm above the centre (z = 100) along its normal.
        auto* offset = child<QDoubleSpinBox>(dock, "clipPlaneOffsetSpinBox");
        QCOMPARE(offset->value(), 20.0);
        offset->setValue(-30);
        QCOMPARE(dock.cuts().clipPlanes[0].origin.z, 70.0);
        child<QPushButton>(dock, "flipClipPlaneButton")->click();
        QCOMPARE(dock.cuts().clipPlanes[0].normal, (Vec3{0, 0, -1}));
        QCOMPARE(offset->value(), 30.0); // the same plane, seen from its other side
        list->item(0)->setCheckState(Qt::Unchecked);
        QVERIFY(dock.cuts().clipPlanes.empty());
        list->item(0)->setCheckState(Qt::Checked);
        QCOMPARE(dock.cuts().clipPlanes.size(), size_t(1));
        child<QPushButton>(dock, "removeClipPlaneButton")->click();
        QVERIFY(dock.cuts().clipPlanes.empty());
        QCOMPARE(list->count(), 0);
        QVERIFY(!child<QPushButton>(dock, "removeClipPlaneButton")->isEnabled());
    }

    // The 3-D view's drags reach the dock: the crop box and the planes that
    // are on change, a plane that is off stays as it was.
    void handleDragsKeepThePlanesThatAreOff() {
        CutDock dock;
        dock.setVolumeBounds(Bounds);
        const CutPlane off{{0, 0, 10}, {0, 0, 1}}, on{{0, 0, 20}, {1, 0, 0}};
        dock.addClipPlane(off);
        dock.addClipPlane(on);
        child<QListWidget>(dock, "clipPlaneList")->item(0)->setCheckState(Qt::Unchecked);
        QSignalSpy spy(&dock, &CutDock::cutsChanged);
        Cuts dragged;
        dragged.crop = CropBox{{-10, -10, 5}, {10, 20, 150}};
        dragged.clipPlanes = {CutPlane{{7, 0, 20}, {1, 0, 0}}};
        dock.setActiveCuts(dragged);
        QCOMPARE(spy.count(), 1);
        QCOMPARE(dock.cuts(), dragged);
        child<QListWidget>(dock, "clipPlaneList")->item(0)->setCheckState(Qt::Checked);
        QCOMPARE(dock.cuts().clipPlanes.at(0), off);
    }

    // The handles' geometry under a parallel camera looking down -z (x to
    // the right, y up, one view pixel per mm): a face handle at its face's
    // centre, a drag across the screen moving it by as many mm; a plane's
    // origin moving along its normal; its tip turning the normal toward the
    // pointer; a drag along a direction that looks into the screen using the
    // drag up the screen.
    void theHandlesFollowThePointer() {
        Camera camera;
        camera.position = {0, 0, 500};
        camera.parallel = true;
        camera.parallelScale = 100; // 200 mm over 200 pixels
        const ViewRays rays(camera, 200, 200);
        Cuts cuts;
        cuts.crop = CropBox{{-50, -40, -30}, {50, 40, 30}};
        cuts.clipPlanes = {CutPlane{{10, 0, 0}, {1, 0, 0}}, CutPlane{{20, 20, 0}, {0, 0, 1}}};
        const CutHandles handles(cuts, *cuts.crop, rays);
        const auto xHigh = handles.handlePosition({CutHandles::Kind::CropFace, 1});
        QVERIFY(xHigh && std::abs(xHigh->x() - 150) < 1e-9 && std::abs(xHigh->y() - 100) < 1e-9);
        QCOMPARE(handles.hit(*xHigh + QPointF(3, 2), 8), std::optional(CutHandles::Grab{CutHandles::Kind::CropFace, 1}));
        QVERIFY(!handles.hit(*xHigh + QPointF(30, 0), 8));
        const Cuts narrower = CutHandles::dragged(cuts, {CutHandles::Kind::CropFace, 1}, rays, *xHigh, *xHigh - QPointF(20, 7));
        QVERIFY(std::abs(narrower.crop->hi.x - 30) < 1e-9);
        QCOMPARE(narrower.crop->lo, cuts.crop->lo);
        // A face cannot pass its opposite.
        const Cuts flat = CutHandles::dragged(cuts, {CutHandles::Kind::CropFace, 1}, rays, *xHigh, *xHigh - QPointF(500, 0));
        QCOMPARE(flat.crop->hi.x, flat.crop->lo.x);
        const QPointF origin = *handles.handlePosition({CutHandles::Kind::PlaneOrigin, 0});
        const Cuts moved = CutHandles::dragged(cuts, {CutHandles::Kind::PlaneOrigin, 0}, rays, origin, origin + QPointF(15, 40));
        QVERIFY(norm(moved.clipPlanes[0].origin - Vec3{25, 0, 0}) < 1e-9);
        const QPointF tip = *handles.handlePosition({CutHandles::Kind::PlaneTip, 0});
        QVERIFY(std::abs(tip.x() - origin.x() - CutHandles::TipPixels) < 1e-9);
        const Cuts turned = CutHandles::dragged(cuts, {CutHandles::Kind::PlaneTip, 0}, rays, tip, origin + QPointF(0, -60));
        QVERIFY(norm(turned.clipPlanes[0].normal - Vec3{0, 1, 0}) < 1e-9); // up the screen is +y
        // The second plane faces the camera: a drag 12 pixels up moves it 12 mm toward it.
        const QPointF facing = *handles.handlePosition({CutHandles::Kind::PlaneOrigin, 1});
        QCOMPARE(handles.hit(facing, 8), std::optional(CutHandles::Grab{CutHandles::Kind::PlaneOrigin, 1})); // not its tip
        const Cuts nearer = CutHandles::dragged(cuts, {CutHandles::Kind::PlaneOrigin, 1}, rays, facing, facing + QPointF(0, -12));
        QVERIFY(norm(nearer.clipPlanes[1].origin - Vec3{20, 20, 12}) < 1e-9);
    }

    void atMostSixPlanes() {
        CutDock dock;
        QSignalSpy asked(&dock, &CutDock::addPlaneRequested);
        child<QPushButton>(dock, "addClipPlaneButton")->click();
        QCOMPARE(asked.count(), 1);
        for (int i = 0; i < 8; ++i)
            dock.addClipPlane({{0, 0, double(i)}, {0, 0, 1}});
        QCOMPARE(dock.cuts().clipPlanes.size(), size_t(Cuts::MaxClipPlanes));
        QVERIFY(!child<QPushButton>(dock, "addClipPlaneButton")->isEnabled());
    }

    // The outline of an axial slice (x right, y down, 2 px per mm): the face
    // nearest the press within reach, none between; a face never passes its
    // opposite; a slice outside the box has no outline.
    void theOutlineFindsAndMovesFaces() {
        VolumeGeometry g;
        g.dims = {100, 100, 50};
        const auto outline = CropOutline::of(g, sliceAxes(g.direction, SliceOrientation::Axial));
        QVERIFY(outline);
        auto toWidget = [](Vec3 p) { return QPointF(2 * p.x, 2 * p.y); };
        const CropBox box{{10, 20, 0}, {40, 60, 30}};
        const auto r = outline->rect(box, {25, 40, 15}, toWidget);
        QCOMPARE(r, std::optional(QRectF(QPointF(20, 40), QPointF(80, 120))));
        QVERIFY(!outline->rect(box, {25, 40, 31}, toWidget));
        QCOMPARE(outline->faceAt(box, {25, 40, 15}, toWidget, {78, 90}, 5), std::optional(CropFace{0, true}));
        QCOMPARE(outline->faceAt(box, {25, 40, 15}, toWidget, {50, 43}, 5), std::optional(CropFace{1, false}));
        QVERIFY(!outline->faceAt(box, {25, 40, 15}, toWidget, {50, 80}, 5));
        QVERIFY(!outline->faceAt(box, {25, 40, 15}, toWidget, {78, 200}, 5)); // beyond the edge's span
        QCOMPARE(CropOutline::moved(box, {0, true}, {35, 0, 0}).hi.x, 35.0);
        QCOMPARE(CropOutline::moved(box, {0, true}, {5, 0, 0}).hi.x, 10.0); // not past lo
        QCOMPARE(CropOutline::moved(box, {1, false}, {0, 70, 0}).lo.y, 60.0);
        Mat3 tilted;
        tilted.m[0][0] = tilted.m[1][1] = std::cos(0.3);
        tilted.m[0][1] = -std::sin(0.3);
        tilted.m[1][0] = std::sin(0.3);
        g.direction = tilted;
        QVERIFY(!CropOutline::of(g, sliceAxes(g.direction, SliceOrientation::Axial))); // no rectangle off the patient axes
    }

    void settersDoNotEmit() {
        CutDock dock;
        dock.setVolumeBounds(Bounds);
        QSignalSpy spy(&dock, &CutDock::cutsChanged);
        Cuts cuts;
        cuts.crop = CropBox{{-200, -5, 10}, {5, 5, 300}}; // past the volume: kept as the scene has it
        cuts.clipPlanes.push_back({{1, 2, 3}, {0, 1, 0}});
        dock.setCuts(cuts);
        dock.setVolumeBounds(Bounds);
        QCOMPARE(spy.count(), 0);
        QCOMPARE(dock.cuts(), cuts);
        dock.setCuts({});
        QVERIFY(dock.cuts().empty());
        QCOMPARE(spy.count(), 0);
    }
};

QTEST_MAIN(TestCutDock)
#include "tst_cutdock.moc"
