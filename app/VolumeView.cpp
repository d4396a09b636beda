#include "VolumeView.h"

#include "OrientationOverlay.h"

#include <QMouseEvent>
#include <QPainter>
#include <QSurfaceFormat>
#include <QWheelEvent>

#include <cmath>

namespace fovea {
namespace {

constexpr double EdgeGrab = 6.0;  // pixels either side of an ROI edge
constexpr double HandleGrab = 8.0; // pixels from a cut's handle that grab it
constexpr int MinRoiSide = 16;
constexpr double ClickSlop = 4.0; // pixels of travel a click may have and still not be a drag

} // namespace

void setDefaultSurfaceFormat() {
    QSurfaceFormat format;
    format.setVersion(3, 3);
    format.setProfile(QSurfaceFormat::CoreProfile);
    QSurfaceFormat::setDefaultFormat(format);
}

VolumeView::VolumeView(QWidget* parent) : QOpenGLWidget(parent) {
    setObjectName("volumeView");
    setAccessibleName("volumeView");
    setFocusPolicy(Qt::StrongFocus);
    setMouseTracking(true);
    setMinimumSize(160, 120);
}

QSize VolumeView::pixelSize() const {
    const qreal dpr = devicePixelRatioF();
    return {std::max(1, int(std::lround(width() * dpr))), std::max(1, int(std::lround(height() * dpr)))};
}

void VolumeView::setFrame(const QImage& frame) {
    m_frame = frame;
    m_message.clear();
    m_frameDirty = true;
    update();
}

void VolumeView::setMessage(const QString& message) {
    m_message = message;
    update();
}

void VolumeView::setRoi(std::optional<PixelRect> roi) {
    m_roi = roi;
    if (roi)
        m_lastRoi = roi;
    update();
}

void VolumeView::setFullResolutionMask(const QImage& mask) {
    m_mask = mask;
    if (m_overlay)
        update();
}

void VolumeView::setOverlayVisible(bool visible) {
    m_overlay = visible;
    update();
}

void VolumeView::setOrientation(std::optional<Camera> camera) {
    if (camera == m_orientation)
        return;
    m_orientation = camera;
    update();
}

EdgeLetters VolumeView::edgeLetters() const {
    return m_orientation && !m_frame.isNull() && m_message.isEmpty() ? fovea::edgeLetters(*m_orientation)
                                                                       : EdgeLetters{};
}

QPointF VolumeView::toPixels(QPointF p) const { return p * devicePixelRatioF(); }

QRectF VolumeView::toWidget(PixelRect r) const {
    const qreal dpr = devicePixelRatioF();
    return {r.x / dpr, r.y / dpr, r.width / dpr, r.height / dpr};
}

void VolumeView::paintGL() {
    QPainter painter(this);
    painter.fillRect(rect(), Qt::black);
    if (!m_frame.isNull())
        painter.drawImage(QRectF(rect()), m_frame);
    if (m_overlay && !m_mask.isNull()) {
        // Full-resolution pixels tinted green, the rest left as they are.
        QImage tint(m_mask.size(), QImage::Format_ARGB32_Premultiplied);
        tint.fill(Qt::transparent);
        for (int y = 0; y < m_mask.height(); ++y) {
            const uchar* in = m_mask.constScanLine(y);
            auto* out = reinterpret_cast<QRgb*>(tint.scanLine(y));
            for (int x = 0; x < m_mask.width(); ++x)
                if (in[x])
                    out[x] = qPremultiply(qRgba(0, 255, 80, 70));
        }
        painter.drawImage(QRectF(rect()), tint);
    }
    if (m_roi) {
        painter.setPen(QPen(QColor(255, 200, 0), 1.5, Qt::DashLine));
        painter.setBrush(Qt::NoBrush);
        painter.drawRect(toWidget(*m_roi));
    }
    if (m_marker && !m_frame.isNull() && m_message.isEmpty()) {
        const double scale = double(width()) / std::max(pixelSize().width(), 1);
        const QPointF c = *m_marker * scale;
        painter.setPen(QPen(QColor(0, 220, 255), 1.5));
        painter.drawLine(c - QPointF(8, 0), c - QPointF(3, 0));
        painter.drawLine(c + QPointF(3, 0), c + QPointF(8, 0));
        painter.drawLine(c - QPointF(0, 8), c - QPointF(0, 3));
        painter.drawLine(c + QPointF(0, 3), c + QPointF(0, 8));
    }
    if (const auto handles = cutHandles(); handles && !m_frame.isNull() && m_message.isEmpty()) {
        painter.setRenderHint(QPainter::Antialiasing);
        handles->paint(painter, double(width()) / std::max(pixelSize().width(), 1));
    }
    if (m_orientation && !m_frame.isNull() && m_message.isEmpty())
        drawOrientation(painter, QRectF(rect()), *m_orientation);
    if (!m_frame.isNull() && m_message.isEmpty())
        drawCornerText(painter, QRectF(rect()), m_annotations);
    if (!m_message.isEmpty()) {
        painter.setPen(Qt::white);
        painter.drawText(rect(), Qt::AlignCenter | Qt::TextWordWrap, m_message);
    }
    painter.end();
    if (m_frameDirty) {
        m_frameDirty = false;
        emit frameShown();
    }
}

void VolumeView::setCrosshairMarker(std::optional<QPointF> pixel) {
    if (pixel == m_marker)
        return;
    m_marker = pixel;
    update();
}

void VolumeView::setAnnotations(const CornerText& text) {
    if (text == m_annotations)
        return;
    m_annotations = text;
    update();
}

void VolumeView::setCutHandles(std::optional<Cuts> cuts, const CropBox& volumeBox) {
    if (cuts && cuts->empty())
        cuts.reset();
    if (cuts == m_cuts && volumeBox == m_volumeBox)
        return;
    m_cuts = std::move(cuts);
    m_volumeBox = volumeBox;
    update();
}

std::optional<ViewRays> VolumeView::rays() const {
    if (!m_orientation)
        return std::nullopt;
    const QSize size = pixelSize();
    return ViewRays(*m_orientation, size.width(), size.height());
}

std::optional<CutHandles> VolumeView::cutHandles() const {
    const auto r = rays();
    if (!m_cuts || !r)
        return std::nullopt;
    return CutHandles(*m_cuts, m_volumeBox, *r);
}

void VolumeView::resizeGL(int, int) { emit pixelSizeChanged(pixelSize()); }

int VolumeView::roiHit(QPointF p) const {
    if (!m_roi)
        return None;
    const double x0 = m_roi->x, y0 = m_roi->y, x1 = x0 + m_roi->width, y1 = y0 + m_roi->height;
    if (p.x() < x0 - EdgeGrab || p.x() > x1 + EdgeGrab || p.y() < y0 - EdgeGrab || p.y() > y1 + EdgeGrab)
        return None;
    int edges = None;
    if (std::abs(p.x() - x0) <= EdgeGrab)
        edges |= Left;
    else if (std::abs(p.x() - x1) <= EdgeGrab)
        edges |= Right;
    if (std::abs(p.y() - y0) <= EdgeGrab)
        edges |= Top;
    else if (std::abs(p.y() - y1) <= EdgeGrab)
        edges |= Bottom;
    if (edges != None)
        return edges;
    return p.x() > x0 && p.x() < x1 && p.y() > y0 && p.y() < y1 ? Inside : None;
}

void VolumeView::updateCursor(QPointF pixel) {
    const int hit = roiHit(pixel);
    if (const auto handles = cutHandles(); handles && handles->hit(pixel, HandleGrab))
        setCursor(Qt::PointingHandCursor);
    else if (hit == Inside)
        setCursor(Qt::SizeAllCursor);
    else if ((hit & (Left | Top)) == (Left | Top) || (hit & (Right | Bottom)) == (Right | Bottom))
        setCursor(Qt::SizeFDiagCursor);
    else if ((hit & (Left | Bottom)) == (Left | Bottom) || (hit & (Right | Top)) == (Right | Top))
        setCursor(Qt::SizeBDiagCursor);
    else if (hit & (Left | Right))
        setCursor(Qt::SizeHorCursor);
    else if (hit & (Top | Bottom))
        setCursor(Qt::SizeVerCursor);
    else
        unsetCursor();
}

void VolumeView::mousePressEvent(QMouseEvent* event) {
    m_lastPos = event->position();
    m_pressPos = event->position();
    m_dragButton = event->button();
    m_roiDragRest = {};
    if (event->button() == Qt::LeftButton && !(event->modifiers() & Qt::ShiftModifier))
        if (const auto handles = cutHandles())
            if ((m_cutDrag = handles->hit(toPixels(event->position()), HandleGrab))) {
                m_cutsAtPress = *m_cuts;
                m_cutPressPixel = toPixels(event->position());
                return;
            }
    m_roiDrag = event->button() == Qt::LeftButton && !(event->modifiers() & Qt::ShiftModifier)
                    ? roiHit(toPixels(event->position()))
                    : None;
    m_panning = event->button() == Qt::MiddleButton ||
                (event->button() == Qt::LeftButton && (event->modifiers() & Qt::ShiftModifier));
    if (m_roiDrag == None)
        emit interactionStarted();
}

void VolumeView::dragRoi(QPointF delta) {
    delta += m_roiDragRest;
    const int dx = int(std::trunc(delta.x())), dy = int(std::trunc(delta.y()));
    m_roiDragRest = delta - QPointF(dx, dy);
    PixelRect r = *m_roi;
    const QSize view = pixelSize();
    if (m_roiDrag == Inside) {
        r.x = std::clamp(r.x + dx, -r.width + MinRoiSide, view.width() - MinRoiSide);
        r.y = std::clamp(r.y + dy, -r.height + MinRoiSide, view.height() - MinRoiSide);
    } else {
        int x0 = r.x, y0 = r.y, x1 = r.x + r.width, y1 = r.y + r.height;
        if (m_roiDrag & Left)
            x0 = std::min(x0 + dx, x1 - MinRoiSide);
        if (m_roiDrag & Right)
            x1 = std::max(x1 + dx, x0 + MinRoiSide);
        if (m_roiDrag & Top)
            y0 = std::min(y0 + dy, y1 - MinRoiSide);
        if (m_roiDrag & Bottom)
            y1 = std::max(y1 + dy, y0 + MinRoiSide);
        r = {x0, y0, x1 - x0, y1 - y0};
    }
    if (r != *m_roi)
        emit roiChangeRequested(r);
}

void VolumeView::mouseMoveEvent(QMouseEvent* event) {
    const QPointF pos = event->position();
    const QPointF delta = pos - m_lastPos;
    m_lastPos = pos;
    if (m_dragButton == Qt::NoButton) {
        updateCursor(toPixels(pos));
        return;
    }
    if (m_cutDrag) {
        if (const auto r = rays())
            emit cutsDragged(CutHandles::dragged(m_cutsAtPress, *m_cutDrag, *r, m_cutPressPixel, toPixels(pos)));
    } else if (m_roiDrag != None && m_roi) {
        dragRoi(delta * devicePixelRatioF());
    } else if (m_panning) {
        emit panRequested(delta.x() * devicePixelRatioF(), delta.y() * devicePixelRatioF());
    } else if (m_dragButton == Qt::LeftButton) {
        // vtkInteractorStyleTrackballCamera: a drag across the view is 20 degrees * MotionFactor(10)
        const double factor = 200.0;
        emit rotateRequested(-delta.x() * factor / std::max(1, width()), delta.y() * factor / std::max(1, height()));
    } else if (m_dragButton == Qt::RightButton) {
        emit zoomRequested(std::pow(1.1, -delta.y() * 10.0 / std::max(1, height())));
    }
}

void VolumeView::mouseReleaseEvent(QMouseEvent* event) {
    if (m_cutDrag) {
        m_cutDrag.reset();
        m_dragButton = Qt::NoButton;
        return;
    }
    const QPointF travel = event->position() - m_pressPos;
    if (m_dragButton == Qt::LeftButton && event->button() == Qt::LeftButton && !m_panning &&
        std::abs(travel.x()) + std::abs(travel.y()) < ClickSlop)
        emit clicked(toPixels(event->position()));
    const bool camera = m_roiDrag == None && m_dragButton != Qt::NoButton;
    m_dragButton = Qt::NoButton;
    m_roiDrag = None;
    m_panning = false;
    if (camera)
        emit interactionFinished();
}

void VolumeView::scaleRoi(double factor) {
    if (!m_roi)
        return;
    const QSize view = pixelSize();
    const int w = std::clamp(int(std::lround(m_roi->width * factor)), MinRoiSide, view.width());
    const int h = std::clamp(int(std::lround(m_roi->height * factor)), MinRoiSide, view.height());
    const int cx = m_roi->x + m_roi->width / 2, cy = m_roi->y + m_roi->height / 2;
    emit roiChangeRequested(PixelRect{cx - w / 2, cy - h / 2, w, h});
}

void VolumeView::wheelEvent(QWheelEvent* event) {
    const double steps = event->angleDelta().y() / 120.0;
    if (steps == 0)
        return;
    if (event->modifiers() & Qt::ControlModifier)
        scaleRoi(std::pow(1.1, steps));
    else
        emit zoomRequested(std::pow(1.1, steps));
}

PixelRect VolumeView::defaultRoi() const {
    // A centred rectangle of the view's aspect covering 10 % of it.
    const QSize v = pixelSize();
    const int w = std::max(MinRoiSide, int(std::lround(v.width() * std::sqrt(0.1))));
    const int h = std::max(MinRoiSide, int(std::lround(v.height() * std::sqrt(0.1))));
    return {(v.width() - w) / 2, (v.height() - h) / 2, w, h};
}

void VolumeView::toggleRoi() {
    emit roiChangeRequested(m_roi ? std::nullopt : std::optional<PixelRect>(m_lastRoi.value_or(defaultRoi())));
}

} // namespace fovea
