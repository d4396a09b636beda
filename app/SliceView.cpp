#include "SliceView.h"

#include "OrientationOverlay.h"
#include "PatientOrientation.h"
#include "WidgetNames.h"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QKeyEvent>
#include <QLineF>
#include <QMenu>
#include <QMouseEvent>
#include <QToolButton>
#include <QSignalBlocker>
#include <QPainter>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>

namespace fovea {
namespace {

constexpr double Margin = 6;
constexpr double ScaleBarShare = 0.25; // the scale bar is at most this much of the width
const QColor CrosshairColour(60, 220, 120, 200);
const QColor RulerColour(255, 170, 40);
const QColor CropColour(250, 230, 70);
constexpr double CropReach = 5; // pixels from a crop edge that grab it
constexpr double HandleReach = 7; // pixels from a rotation handle that grab it
constexpr double HandleShare = 0.38; // a handle's distance from the crosshair, of the smaller side
constexpr double Degrees = 180.0 / 3.14159265358979323846;

QString viewName(SliceOrientation o) {
    return QString::fromLatin1(sliceOrientationName(o)) + "SliceView";
}

QString title(SliceOrientation o) {
    const QString name = QString::fromLatin1(sliceOrientationName(o));
    return name.left(1).toUpper() + name.mid(1);
}

} // namespace

SliceView::SliceView(SliceOrientation orientation, QWidget* parent)
    : QWidget(parent), m_orientation(orientation) {
    named(this, viewName(orientation));
    setMinimumSize(120, 120);
    setFocusPolicy(Qt::StrongFocus);
    setMouseTracking(false);
    setAttribute(Qt::WA_OpaquePaintEvent);
    m_slabBar = buildSlabBar();
}

// The slab's thickness and mode, small, over the view's top right corner.
QWidget* SliceView::buildSlabBar() {
    auto* bar = named(new QWidget(this), "slabBar");
    auto* layout = new QHBoxLayout(bar);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->setSpacing(2);
    m_slabThickness = named(new QDoubleSpinBox(bar), "slabThicknessSpinBox");
    m_slabThickness->setRange(0, 200);
    m_slabThickness->setDecimals(1);
    m_slabThickness->setSingleStep(1);
    m_slabThickness->setSuffix(tr(" mm"));
    m_slabThickness->setSpecialValueText(tr("thin"));
    m_slabThickness->setToolTip(tr("Slab thickness along the view's normal (0: the plane alone)"));
    m_slabMode = named(new QComboBox(bar), "slabModeCombo");
    m_slabMode->addItem(tr("MIP"), int(Blend::Mip));
    m_slabMode->addItem(tr("MinIP"), int(Blend::MinIp));
    m_slabMode->addItem(tr("Mean"), int(Blend::Average));
    m_slabMode->setToolTip(tr("How the slab's planes make a pixel: their maximum, minimum or mean"));
    layout->addWidget(m_slabThickness);
    layout->addWidget(m_slabMode);
    layout->addWidget(buildClipButton(bar));
    layout->addWidget(buildAxesButton(bar));
    auto changed = [this] {
        setSlab({m_slabThickness->value(), Blend(m_slabMode->currentData().toInt())});
    };
    connect(m_slabThickness, &QDoubleSpinBox::valueChanged, this, changed);
    connect(m_slabMode, &QComboBox::currentIndexChanged, this, changed);
    bar->adjustSize();
    return bar;
}

// "Clip here": a clip plane in the slice shown, keeping one side of it.
QToolButton* SliceView::buildClipButton(QWidget* bar) {
    auto* button = named(new QToolButton(bar), "clipHereButton");
    button->setText(tr("Clip"));
    button->setToolTip(tr("Clip the 3-D view at this slice"));
    button->setPopupMode(QToolButton::InstantPopup);
    auto* menu = new QMenu(button);
    for (double side : {1.0, -1.0}) {
        QAction* keep = menu->addAction(QString());
        keep->setObjectName(side > 0 ? "clipKeepAlongNormalAction" : "clipKeepAgainstNormalAction");
        connect(keep, &QAction::triggered, this, [this, side] {
            if (const auto plane = planeShown(side))
                emit clipHereRequested(*plane);
        });
    }
    // The sides' names follow the volume's directions, known once it is set.
    connect(menu, &QMenu::aboutToShow, this, [this, menu] {
        for (QAction* keep : menu->actions()) {
            const double side = keep->objectName() == "clipKeepAlongNormalAction" ? 1.0 : -1.0;
            const auto plane = planeShown(side);
            keep->setEnabled(plane.has_value());
            keep->setText(plane ? tr("Clip here, keep %1").arg(QString::fromStdString(patientDirection(plane->normal)))
                                : tr("Clip here"));
        }
    });
    button->setMenu(menu);
    return button;
}

// Back to the acquisition axes: enabled while the planes are tilted.
QToolButton* SliceView::buildAxesButton(QWidget* bar) {
    m_axesButton = named(new QToolButton(bar), "resetPlanesButton");
    m_axesButton->setText(tr("Axes"));
    m_axesButton->setToolTip(tr("Turn the slice planes back to the acquisition axes"));
    m_axesButton->setEnabled(false);
    connect(m_axesButton, &QToolButton::clicked, this, &SliceView::resetTiltRequested);
    return m_axesButton;
}

std::optional<CutPlane> SliceView::planeShown(double side) const {
    if (!m_volume)
        return std::nullopt;
    return CutPlane{pointAt(QPointF(width() / 2.0, height() / 2.0)), side * m_plane.normal};
}

void SliceView::setTilt(const Mat3& tilt) {
    if (tilt == m_tilt)
        return;
    const SlicePlane before = m_plane;
    m_plane = tiltedPlane(m_geometry, m_axes, tilt, m_plane, m_crosshair);
    m_oblique = !(m_plane == indexPlane(m_geometry, m_axes));
    m_tilt = tilt;
    m_axesButton->setEnabled(!isUntilted(tilt));
    if (!(m_plane == before)) {
        clearRuler();
        m_imageDirty = true;
    }
    update(); // the crosshair's lines turn in every view
}

double SliceView::depthOfCrosshair() const {
    return planeCoordinates(m_plane, m_crosshair).depth;
}

void SliceView::placeSlabBar() {
    m_slabBar->move(std::max(0, width() - m_slabBar->width() - int(Margin)), int(Margin));
}

void SliceView::setSlab(SliceSlab slab) {
    if (!(slab.thicknessMm >= 0) || !std::isfinite(slab.thicknessMm))
        slab.thicknessMm = 0;
    if (slab.mode == Blend::Composite)
        slab.mode = Blend::Mip;
    {
        const QSignalBlocker a(m_slabThickness), b(m_slabMode);
        m_slabThickness->setValue(slab.thicknessMm);
        m_slabMode->setCurrentIndex(m_slabMode->findData(int(slab.mode)));
    }
    if (slab == m_slab)
        return;
    m_slab = slab;
    m_imageDirty = true;
    update();
}

void SliceView::setVolume(std::shared_ptr<const Volume> volume) {
    m_volume = std::move(volume);
    m_geometry = m_volume ? m_volume->geometry() : VolumeGeometry{};
    m_axes = sliceAxes(m_geometry.direction, m_orientation);
    m_tilt = {};
    m_plane = indexPlane(m_geometry, m_axes);
    m_oblique = false;
    m_axesButton->setEnabled(false);
    m_navigation = {};
    clearRuler();
    refit();
}

void SliceView::setWindow(WindowLevel window) {
    if (window == m_window)
        return;
    m_window = window;
    m_imageDirty = true;
    update();
}

void SliceView::setInterpolation(SliceInterpolation interpolation) {
    if (interpolation == m_interpolation)
        return;
    m_interpolation = interpolation;
    m_imageDirty = true;
    update();
}

void SliceView::setCrosshair(Vec3 point) {
    const int64_t before = sliceIndex();
    const double depthBefore = depthOfCrosshair();
    m_crosshair = point;
    if (oblique() ? depthOfCrosshair() != depthBefore : sliceIndex() != before)
        clearRuler();
    update();
}

int64_t SliceView::sliceCount() const {
    return m_volume ? m_geometry.dims[m_axes.normal] : 0;
}

int64_t SliceView::sliceIndex() const {
    if (!m_volume)
        return -1;
    const double k = m_volume->worldToIndex(m_crosshair)[m_axes.normal];
    if (!std::isfinite(k))
        return 0;
    return std::clamp<int64_t>(std::llround(std::clamp(k, -1.0, double(sliceCount()))), 0,
                               sliceCount() - 1);
}

SliceViewport SliceView::logicalViewport() const {
    const double dpr = devicePixelRatioF();
    return {m_viewport.mmPerPixel * dpr, m_viewport.leftMm, m_viewport.topMm};
}

QPointF SliceView::widgetPosition(Vec3 point) const {
    if (!m_volume)
        return {};
    const SliceViewport vp = logicalViewport();
    if (oblique()) {
        const PlaneCoordinates at = planeCoordinates(m_plane, point);
        return {(at.u - vp.leftMm) / vp.mmPerPixel, (at.v - vp.topMm) / vp.mmPerPixel};
    }
    const auto xy =
        sliceScreenOf(m_geometry, m_axes, vp, m_volume->worldToIndex(point));
    return {xy[0], xy[1]};
}

Vec3 SliceView::pointAt(QPointF widgetPos) const {
    if (!m_volume)
        return m_crosshair;
    if (oblique()) {
        const SliceViewport vp = logicalViewport();
        return planePoint(m_plane, {vp.leftMm + widgetPos.x() * vp.mmPerPixel, vp.topMm + widgetPos.y() * vp.mmPerPixel,
                                    depthOfCrosshair()});
    }
    const double normal = m_volume->worldToIndex(m_crosshair)[m_axes.normal];
    return m_volume->indexToWorld(
        sliceIndexAt(m_geometry, m_axes, logicalViewport(), normal, widgetPos.x(), widgetPos.y()));
}

std::optional<double> SliceView::rulerMm() const {
    if (!m_rulerFrom || !m_rulerTo)
        return std::nullopt;
    return norm(*m_rulerTo - *m_rulerFrom);
}

QString SliceView::rulerText() const {
    const auto mm = rulerMm();
    return mm ? tr("%1 mm").arg(*mm, 0, 'f', 1) : QString();
}

void SliceView::clearRuler() {
    if (!m_rulerFrom && !m_rulerTo)
        return;
    m_rulerFrom.reset();
    m_rulerTo.reset();
    m_measuring = false;
    emit rulerChanged();
    update();
}

QString SliceView::edgeLetter(Qt::Edge edge) const {
    if (!m_volume)
        return {};
    const EdgeLetters letters = planeEdgeLetters(m_plane);
    switch (edge) {
    case Qt::LeftEdge:
        return QString::fromStdString(letters.left);
    case Qt::RightEdge:
        return QString::fromStdString(letters.right);
    case Qt::TopEdge:
        return QString::fromStdString(letters.top);
    case Qt::BottomEdge:
        break;
    }
    return QString::fromStdString(letters.bottom);
}

QSize SliceView::devicePixels() const {
    const double dpr = devicePixelRatioF();
    return {std::max(1, int(std::lround(width() * dpr))), std::max(1, int(std::lround(height() * dpr)))};
}

void SliceView::refit() {
    const QSize size = devicePixels();
    m_fitted = fitSlice(m_geometry, m_axes, size.width(), size.height());
    m_viewport = navigate(m_fitted, size.width(), size.height(), m_navigation);
    m_imageDirty = true;
    update();
}

void SliceView::setNavigation(SliceNavigation navigation) {
    navigation.zoom = std::clamp(navigation.zoom, SliceNavigation::MinZoom, SliceNavigation::MaxZoom);
    if (!std::isfinite(navigation.panRightMm) || !std::isfinite(navigation.panDownMm))
        navigation.panRightMm = navigation.panDownMm = 0;
    if (navigation == m_navigation)
        return;
    m_navigation = navigation;
    refit();
}

void SliceView::renderImage() {
    const double dpr = devicePixelRatioF();
    const QSize size(std::max(1, int(std::lround(width() * dpr))),
                     std::max(1, int(std::lround(height() * dpr))));
    if (m_image.size() != size)
        m_image = QImage(size, QImage::Format_Grayscale8);
    m_image.setDevicePixelRatio(dpr);
    m_imageSlice = sliceIndex();
    m_imageDepth = depthOfCrosshair();
    if (m_volume && oblique())
        renderObliqueSlice(*m_volume, m_plane, m_imageDepth, m_viewport, m_window, m_interpolation, m_image.bits(),
                           m_image.bytesPerLine(), size.width(), size.height(), m_slab);
    else if (m_volume)
        renderSlice(*m_volume, m_axes, m_imageSlice, m_viewport, m_window, m_interpolation,
                    m_image.bits(), m_image.bytesPerLine(), size.width(), size.height(), m_slab);
    else
        m_image.fill(0);
    m_imageDirty = false;
}

QImage SliceView::sliceImageAt(int scale) const {
    if (scale <= 1 || !m_volume)
        return m_image;
    const int w = m_image.width() * scale, h = m_image.height() * scale;
    QImage image(w, h, QImage::Format_Grayscale8);
    SliceViewport finer = m_viewport; // the same top-left corner, pixels `scale` times smaller
    finer.mmPerPixel /= scale;
    if (oblique())
        renderObliqueSlice(*m_volume, m_plane, m_imageDepth, finer, m_window, m_interpolation, image.bits(),
                           image.bytesPerLine(), w, h, m_slab);
    else
        renderSlice(*m_volume, m_axes, m_imageSlice, finer, m_window, m_interpolation, image.bits(),
                    image.bytesPerLine(), w, h, m_slab);
    return image;
}

void SliceView::paintEvent(QPaintEvent*) {
    if (m_imageDirty || (oblique() ? m_imageDepth != depthOfCrosshair() : m_imageSlice != sliceIndex()))
        renderImage();
    QPainter painter(this);
    painter.drawImage(QPointF(0, 0), m_image);
    if (!m_volume)
        return;
    painter.setRenderHint(QPainter::Antialiasing);
    drawCrosshair(painter);
    drawRuler(painter);
    drawCropOutline(painter);
    drawEdgeLetters(painter, QRectF(rect()), planeEdgeLetters(m_plane));
    drawCaption(painter);
    drawScaleBar(painter);
    drawCornerText(painter, QRectF(rect()), {{}, {}, annotationLines(), {}}, Margin);
}

std::array<QPointF, 2> SliceView::crosshairDirections() const {
    std::array<QPointF, 2> out;
    size_t n = 0;
    for (SliceOrientation other : AllSliceOrientations) {
        if (other == m_orientation)
            continue;
        const Vec3 normal = tiltedPlane(m_geometry, sliceAxes(m_geometry.direction, other), m_tilt, {}, {}).normal;
        const Vec3 along = cross(normal, m_plane.normal);
        const QPointF d(dot(along, m_plane.right), dot(along, m_plane.down));
        const double length = std::hypot(d.x(), d.y());
        out[n] = length > 1e-9 ? d / length : QPointF(n == 0 ? 1 : 0, n == 0 ? 0 : 1);
        ++n;
    }
    return out;
}

double SliceView::handleDistance() const {
    return HandleShare * std::min(width(), height());
}

std::vector<QPointF> SliceView::rotationHandles() const {
    std::vector<QPointF> handles;
    if (!m_volume)
        return handles;
    const QPointF c = widgetPosition(m_crosshair);
    for (QPointF d : crosshairDirections())
        for (double side : {1.0, -1.0})
            handles.push_back(c + side * handleDistance() * d);
    return handles;
}

void SliceView::drawCrosshair(QPainter& painter) const {
    const QPointF c = widgetPosition(m_crosshair);
    const double reach = 2.0 * std::hypot(width(), height());
    painter.setPen(QPen(CrosshairColour, 1.0));
    for (QPointF d : crosshairDirections())
        painter.drawLine(c - reach * d, c + reach * d);
    painter.setBrush(CrosshairColour);
    for (QPointF handle : rotationHandles())
        painter.drawEllipse(handle, 3.0, 3.0);
    painter.setBrush(Qt::NoBrush);
}

void SliceView::setCropBox(std::optional<CropBox> box) {
    if (box == m_crop)
        return;
    m_crop = box;
    update();
}

void SliceView::drawCropOutline(QPainter& painter) const {
    painter.setPen(QPen(CropColour, 1.5, Qt::DashLine));
    painter.drawPolygon(cropOutline());
}

QPolygonF SliceView::cropOutline() const {
    if (!m_crop || !m_volume)
        return {};
    const auto outline = CropOutline::of(m_geometry, m_axes);
    if (outline && !oblique()) {
        const auto r = outline->rect(*m_crop, m_crosshair, [this](Vec3 p) { return widgetPosition(p); });
        return r ? QPolygonF({r->topLeft(), r->topRight(), r->bottomRight(), r->bottomLeft()}) : QPolygonF();
    }
    QPolygonF section;
    for (Vec3 corner : planeSection({pointAt(QPointF(width() / 2.0, height() / 2.0)), m_plane.normal}, *m_crop))
        section << widgetPosition(corner);
    return section;
}

std::optional<CropFace> SliceView::cropFaceAt(QPointF widgetPos) const {
    const auto outline = CropOutline::of(m_geometry, m_axes);
    if (!m_crop || !outline || oblique())
        return std::nullopt;
    return outline->faceAt(*m_crop, m_crosshair, [this](Vec3 p) { return widgetPosition(p); }, widgetPos, CropReach);
}

void SliceView::drawRuler(QPainter& painter) const {
    if (!m_rulerFrom || !m_rulerTo)
        return;
    const QPointF a = widgetPosition(*m_rulerFrom), b = widgetPosition(*m_rulerTo);
    painter.setPen(QPen(RulerColour, 1.5));
    painter.drawLine(a, b);
    for (QPointF end : {a, b})
        painter.drawEllipse(end, 2.5, 2.5);
    painter.drawText(b + QPointF(6, -6), rulerText());
}

// Both are set with every frame the window requests: unchanged, no repaint.
void SliceView::setAnnotationsShown(bool shown) {
    if (shown == m_annotations)
        return;
    m_annotations = shown;
    update();
}

void SliceView::setSliceThickness(double mm) {
    const double thickness = std::isfinite(mm) && mm > 0 ? mm : 0;
    if (thickness == m_sliceThicknessMm)
        return;
    m_sliceThicknessMm = thickness;
    update();
}

QStringList SliceView::annotationLines() const {
    if (!m_annotations || !m_volume)
        return {};
    QStringList lines{tr("W %1  L %2").arg(m_window.width, 0, 'f', 0).arg(m_window.level, 0, 'f', 0),
                      tr("Loc %1 mm").arg(dot(m_crosshair, m_plane.normal), 0, 'f', 1)};
    if (m_slab.thicknessMm > 0)
        lines << tr("Slab %1 mm").arg(m_slab.thicknessMm, 0, 'f', 1);
    else if (m_sliceThicknessMm > 0)
        lines << tr("Thk %1 mm").arg(m_sliceThicknessMm, 0, 'f', 2);
    return lines;
}

QString SliceView::captionText() const {
    if (oblique()) {
        QString text = tr("%1 oblique %2°").arg(title(m_orientation)).arg(tiltDegrees(m_geometry, m_axes, m_plane), 0, 'f', 0);
        const int64_t planes = obliqueSlabPlanes(m_geometry, m_slab.thicknessMm);
        if (planes > 1)
            text += tr(" · %1 %2 mm").arg(m_slabMode->currentText()).arg(double(planes) * obliqueStepMm(m_geometry), 0, 'f', 1);
        return text;
    }
    QString text = tr("%1 %2/%3").arg(title(m_orientation)).arg(sliceIndex() + 1).arg(sliceCount());
    const int64_t planes = slabPlanes(m_geometry, m_axes, m_slab.thicknessMm);
    if (m_volume && planes > 1)
        text += tr(" · %1 %2 mm").arg(m_slabMode->currentText()).arg(double(planes) * m_geometry.spacing[m_axes.normal], 0, 'f', 1);
    return text;
}

void SliceView::drawCaption(QPainter& painter) const {
    painter.setPen(QColor(220, 220, 220));
    painter.drawText(QRectF(rect()).adjusted(Margin, Margin, -Margin, -Margin), Qt::AlignLeft | Qt::AlignTop,
                     captionText());
}

void SliceView::drawScaleBar(QPainter& painter) const {
    const double mmPerPixel = logicalViewport().mmPerPixel;
    const double mm = scaleBarMm(ScaleBarShare * width() * mmPerPixel);
    if (!(mm > 0))
        return;
    const double length = mm / mmPerPixel;
    const QPointF right(width() - Margin - 8, height() - Margin - 18);
    const QPointF left = right - QPointF(length, 0);
    painter.setPen(QPen(Qt::white, 2.0));
    painter.drawLine(left, right);
    painter.drawLine(left, left - QPointF(0, 4));
    painter.drawLine(right, right - QPointF(0, 4));
    painter.drawText(QRectF(left.x(), right.y() + 2, length, 16), Qt::AlignHCenter | Qt::AlignTop,
                     QString::fromStdString(scaleBarLabel(mm)));
}

void SliceView::resizeEvent(QResizeEvent*) {
    placeSlabBar();
    refit();
}

void SliceView::moveCrosshairTo(QPointF widgetPos) {
    if (!m_volume)
        return;
    m_crosshair = pointAt(widgetPos);
    update();
    emit crosshairMoved(m_crosshair);
}

void SliceView::mousePressEvent(QMouseEvent* event) {
    if (!m_volume)
        return;
    if (event->button() == Qt::MiddleButton) {
        m_panFrom = event->position();
        m_navigationAtPress = m_navigation;
        return;
    }
    if (event->button() == Qt::RightButton) {
        m_windowFrom = event->position();
        m_windowAtPress = m_window;
        return;
    }
    if (event->button() != Qt::LeftButton)
        return;
    if (event->modifiers() & Qt::ShiftModifier) {
        m_rulerFrom = m_rulerTo = pointAt(event->position());
        m_measuring = true;
        update();
        return;
    }
    if ((m_cropDrag = cropFaceAt(event->position())))
        return;
    for (QPointF handle : rotationHandles())
        if (QLineF(handle, event->position()).length() <= HandleReach) {
            const QPointF from = event->position() - widgetPosition(m_crosshair);
            m_turnFrom = std::atan2(from.y(), from.x());
            m_tiltAtPress = m_tilt;
            return;
        }
    m_dragging = true;
    moveCrosshairTo(event->position());
}

void SliceView::mouseMoveEvent(QMouseEvent* event) {
    if (m_panFrom) { // the slice follows the mouse
        const QPointF moved = (event->position() - *m_panFrom) * devicePixelRatioF();
        SliceNavigation n = m_navigationAtPress;
        n.panRightMm -= moved.x() * m_viewport.mmPerPixel;
        n.panDownMm -= moved.y() * m_viewport.mmPerPixel;
        setNavigation(n);
    } else if (m_windowFrom) { // as Horos: across is the width, down raises the level
        const QPointF moved = event->position() - *m_windowFrom;
        const double perPixel = std::max(0.5, m_windowAtPress.width / 256.0);
        const WindowLevel w{m_windowAtPress.level + moved.y() * perPixel,
                            std::max(1.0, m_windowAtPress.width + moved.x() * perPixel)};
        if (!(w == m_window)) {
            setWindow(w);
            emit windowDragged(w);
        }
    } else if (m_turnFrom) { // the other planes turn about this view's normal, their lines after the pointer
        const QPointF to = event->position() - widgetPosition(m_crosshair);
        const double turn = std::atan2(to.y(), to.x()) - *m_turnFrom;
        emit tiltDragged(rotationAbout(cross(m_plane.right, m_plane.down), turn) * m_tiltAtPress);
    } else if (m_cropDrag && m_crop) {
        m_crop = CropOutline::moved(*m_crop, *m_cropDrag, pointAt(event->position()));
        update();
        emit cropBoxDragged(*m_crop);
    } else if (m_measuring) {
        m_rulerTo = pointAt(event->position());
        update();
    } else if (m_dragging) {
        moveCrosshairTo(event->position());
    }
}

void SliceView::mouseReleaseEvent(QMouseEvent* event) {
    if (m_measuring) {
        m_rulerTo = pointAt(event->position());
        m_measuring = false;
        update();
        emit rulerChanged();
    }
    m_dragging = false;
    if (event->button() == Qt::LeftButton) {
        m_cropDrag.reset();
        m_turnFrom.reset();
    }
    if (event->button() == Qt::MiddleButton)
        m_panFrom.reset();
    if (event->button() == Qt::RightButton)
        m_windowFrom.reset();
}

void SliceView::mouseDoubleClickEvent(QMouseEvent* event) {
    if (event->button() == Qt::LeftButton)
        setNavigation({});
}

void SliceView::wheelEvent(QWheelEvent* event) {
    const int steps = event->angleDelta().y() / 120;
    if (!(event->modifiers() & Qt::ControlModifier)) {
        pageBy(steps);
        return;
    }
    const QSize size = devicePixels();
    const QPointF at = event->position() * devicePixelRatioF();
    setNavigation(zoomedAbout(m_fitted, size.width(), size.height(), m_navigation, std::pow(1.25, steps), at.x(),
                              at.y()));
}

void SliceView::pageBy(int steps) {
    if (steps == 0 || !m_volume)
        return;
    if (oblique()) { // along the oblique normal, kept inside the volume's box of voxel centres
        const Vec3 moved = m_crosshair + double(steps) * obliqueStepMm(m_geometry) * m_plane.normal;
        const Vec3 ijk = m_volume->worldToIndex(moved);
        for (int a = 0; a < 3; ++a)
            if (ijk[a] < -0.5 || ijk[a] > double(m_geometry.dims[a]) - 0.5)
                return;
        setCrosshair(moved);
        emit crosshairMoved(m_crosshair);
        return;
    }
    Vec3 ijk = m_volume->worldToIndex(m_crosshair);
    ijk[m_axes.normal] = double(std::clamp<int64_t>(sliceIndex() + steps, 0, sliceCount() - 1));
    setCrosshair(m_volume->indexToWorld(ijk));
    emit crosshairMoved(m_crosshair);
}

void SliceView::keyPressEvent(QKeyEvent* event) {
    switch (event->key()) {
    case Qt::Key_Escape:
        clearRuler();
        return;
    case Qt::Key_PageUp:
    case Qt::Key_Up:
        pageBy(1);
        return;
    case Qt::Key_PageDown:
    case Qt::Key_Down:
        pageBy(-1);
        return;
    default:
        QWidget::keyPressEvent(event);
    }
}

} // namespace fovea
