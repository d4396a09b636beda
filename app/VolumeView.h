#pragma once

#include "Annotations.h"
#include "CpuRayCaster.h"
#include "CutHandles.h"
#include "PatientOrientation.h"
#include "RenderController.h"

#include <QImage>
#include <QOpenGLWidget>
#include <QPoint>
#include <QRect>

#include <optional>

namespace fovea {

// The GL format every view and test asks for: 3.3 core. Call it before the
// QApplication is constructed.
void setDefaultSurfaceFormat();

// The view: shows the last composed frame, the ROI outline and optionally
// which pixels are full resolution, and turns the mouse into camera and ROI
// motions. VTK's trackball bindings: left rotate, middle or Shift+left pan,
// right drag or wheel zoom (R, the window's resetCameraAction, resets). The
// ROI lens: drag inside it to move it, drag its edges or corners or
// Ctrl+wheel to resize it, L (roiToggleAction) toggles it. The
// cuts' handles (CutHandles), when shown, take a left press before both.
// The context pass has a GL context of its own (OffscreenGlRunner).
class VolumeView : public QOpenGLWidget {
    Q_OBJECT
  public:
    explicit VolumeView(QWidget* parent = nullptr);

    void setFrame(const QImage& frame);
    // The last composed frame, for tests and screenshots (no outline).
    QImage lastFrame() const { return m_frame; }
    void setMessage(const QString& message);
    // The view size in device pixels, the size frames are rendered at.
    QSize pixelSize() const;

    // The ROI in view pixels (top-left origin); none hides it.
    void setRoi(std::optional<PixelRect> roi);
    std::optional<PixelRect> roi() const { return m_roi; }
    // The lens off, or back where it was (centred, 10 % of the view, at first).
    void toggleRoi();
    // Pixels to tint as full resolution (view-sized, non-zero = full), or none.
    void setFullResolutionMask(const QImage& mask);
    void setOverlayVisible(bool visible);
    bool overlayVisible() const { return m_overlay; }
    // The camera the patient orientation (edge letters, corner marker) is
    // drawn for; none hides it.
    void setOrientation(std::optional<Camera> camera);
    // The letters at the edges as drawn (empty when hidden), for tests.
    EdgeLetters edgeLetters() const;
    // Where the slice views' crosshair projects, in view pixels; none hides
    // its marker.
    void setCrosshairMarker(std::optional<QPointF> pixel);
    std::optional<QPointF> crosshairMarker() const { return m_marker; }
    // The crop box and clip planes to draw with their handles over the
    // frame, seen by the orientation's camera (none hides them); the planes'
    // outlines are cut to the crop box, else to `volumeBox`.
    void setCutHandles(std::optional<Cuts> cuts, const CropBox& volumeBox);
    // The text in the corners (the patient, the study, the mode); empty: none.
    void setAnnotations(const CornerText& text);
    const CornerText& annotations() const { return m_annotations; }
    // The handles as drawn now (none when hidden), for tests and automation.
    std::optional<CutHandles> cutHandles() const;

  signals:
    void rotateRequested(double azimuthDegrees, double elevationDegrees);
    void zoomRequested(double factor);
    void panRequested(double dxPixels, double dyPixels);
    void roiChangeRequested(std::optional<fovea::PixelRect> roi);
    void interactionStarted();
    void interactionFinished();
    void pixelSizeChanged(QSize size);
    // A left click that did not drag (under ClickSlop pixels of travel), at
    // this view position in pixels (the slice layout picks there).
    void clicked(QPointF pixel);
    void frameShown();
    // A handle dragged: the cuts it makes.
    void cutsDragged(const fovea::Cuts& cuts);

  protected:
    void paintGL() override;
    void resizeGL(int w, int h) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;

  private:
    enum Edge { None = 0, Left = 1, Right = 2, Top = 4, Bottom = 8, Inside = 16 };
    int roiHit(QPointF pixel) const;
    QPointF toPixels(QPointF widgetPos) const;
    QRectF toWidget(PixelRect r) const;
    void dragRoi(QPointF pixelDelta);
    void scaleRoi(double factor);
    PixelRect defaultRoi() const;
    void updateCursor(QPointF pixel);
    std::optional<ViewRays> rays() const;

    QImage m_frame;
    QImage m_mask;
    QString m_message;
    std::optional<PixelRect> m_roi;
    std::optional<PixelRect> m_lastRoi; // what L brings back
    bool m_overlay = false;
    std::optional<Camera> m_orientation;
    QPointF m_lastPos;
    QPointF m_pressPos;
    std::optional<QPointF> m_marker;
    QPointF m_roiDragRest; // sub-pixel remainder of ROI drags
    Qt::MouseButton m_dragButton = Qt::NoButton;
    bool m_panning = false;
    int m_roiDrag = None;
    bool m_frameDirty = false;
    CornerText m_annotations;
    std::optional<Cuts> m_cuts;
    CropBox m_volumeBox;
    std::optional<CutHandles::Grab> m_cutDrag; // a handle being dragged
    Cuts m_cutsAtPress;
    QPointF m_cutPressPixel;
};

} // namespace fovea
