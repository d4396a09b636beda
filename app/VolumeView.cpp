#include "VolumeView.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QSurfaceFormat>
#include <QWheelEvent>

#include <cmath>

namespace fovea {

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

void VolumeView::paintGL() {
    QPainter painter(this);
    painter.fillRect(rect(), Qt::black);
    if (!m_frame.isNull())
        painter.drawImage(QRectF(rect()), m_frame);
    if (!m_message.isEmpty()) {
        painter.setPen(Qt::white);
        painter.drawText(rect(), Qt::AlignCenter, m_message);
    }
    painter.end();
    if (m_frameDirty) {
        m_frameDirty = false;
        emit frameShown();
    }
}

void VolumeView::resizeGL(int, int) { emit pixelSizeChanged(pixelSize()); }

void VolumeView::mousePressEvent(QMouseEvent* event) {
    m_lastPos = event->position().toPoint();
    m_dragButton = event->button();
}

void VolumeView::mouseMoveEvent(QMouseEvent* event) {
    const QPoint pos = event->position().toPoint();
    const QPoint delta = pos - m_lastPos;
    m_lastPos = pos;
    if (m_dragButton == Qt::LeftButton) {
        // vtkInteractorStyleTrackballCamera: a drag across the view is 20 degrees * MotionFactor(10)
        const double factor = 200.0;
        emit rotateRequested(-delta.x() * factor / std::max(1, width()),
                             delta.y() * factor / std::max(1, height()));
    } else if (m_dragButton == Qt::RightButton) {
        emit zoomRequested(std::pow(1.1, -delta.y() * 10.0 / std::max(1, height())));
    }
}

void VolumeView::mouseReleaseEvent(QMouseEvent*) { m_dragButton = Qt::NoButton; }

void VolumeView::wheelEvent(QWheelEvent* event) {
    const double steps = event->angleDelta().y() / 120.0;
    if (steps != 0)
        emit zoomRequested(std::pow(1.1, steps));
}

void VolumeView::keyPressEvent(QKeyEvent* event) {
    if (event->key() == Qt::Key_R)
        emit resetCameraRequested();
    else
        QOpenGLWidget::keyPressEvent(event);
}

} // namespace fovea
