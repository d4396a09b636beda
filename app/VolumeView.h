#pragma once

#include <QImage>
#include <QOpenGLWidget>
#include <QPoint>

namespace fovea {

// The GL format every view and test asks for: 3.3 core. Call it before the
// QApplication is constructed.
void setDefaultSurfaceFormat();

// The view: shows the last composed frame and turns the mouse into camera
// motions with VTK's trackball bindings (left rotate, right drag or wheel
// zoom, R reset). It renders nothing itself; the RenderController does.
class VolumeView : public QOpenGLWidget {
    Q_OBJECT
  public:
    explicit VolumeView(QWidget* parent = nullptr);

    void setFrame(const QImage& frame);
    // The last composed frame, for tests and screenshots.
    QImage lastFrame() const { return m_frame; }
    void setMessage(const QString& message);
    // The view size in device pixels, the size frames are rendered at.
    QSize pixelSize() const;

  signals:
    void rotateRequested(double azimuthDegrees, double elevationDegrees);
    void zoomRequested(double factor);
    void resetCameraRequested();
    void pixelSizeChanged(QSize size);
    void frameShown();

  protected:
    void paintGL() override;
    void resizeGL(int w, int h) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;
    void keyPressEvent(QKeyEvent* event) override;

  private:
    QImage m_frame;
    QString m_message;
    QPoint m_lastPos;
    Qt::MouseButton m_dragButton = Qt::NoButton;
    bool m_frameDirty = false;
};

} // namespace fovea
