#pragma once

#include "Annotations.h"
#include "CropOutline.h"
#include "Cuts.h"
#include "ObliqueSlice.h"
#include "SliceImage.h"
#include "Volume.h"

#include <QImage>
#include <QPolygonF>
#include <QWidget>

class QComboBox;
class QDoubleSpinBox;
class QToolButton;
#include <array>
#include <memory>
#include <vector>
#include <optional>

namespace fovea {

// One slice view of the "3D + slices" layout: the index plane through the
// crosshair (or, tilted, the oblique plane through it), fitted to the widget
// in the radiological layout, through the W/L window; the crosshair's lines
// (where the other two views' planes cut this one) with a rotation handle
// near each end, the patient directions at the edges, the slice number and a
// millimetre scale bar over it. Left click or drag moves the crosshair in
// the plane, a left drag on a handle turns the other two planes about this
// view's normal, the wheel pages slices, Shift + left drag measures a
// distance in mm (Esc clears it). The slab controls at the top right make it
// a thick slice: the maximum, minimum or mean over that many millimetres
// along the view's normal.
class SliceView : public QWidget {
    Q_OBJECT
  public:
    SliceView(SliceOrientation orientation, QWidget* parent = nullptr);

    SliceOrientation orientation() const { return m_orientation; }
    void setVolume(std::shared_ptr<const Volume> volume);
    void setWindow(WindowLevel window);
    WindowLevel window() const { return m_window; }
    void setInterpolation(SliceInterpolation interpolation);
    // The thick slice shown (its own controls, slabThicknessSpinBox and
    // slabModeCombo, set it too): 0 mm is the plane alone.
    void setSlab(SliceSlab slab);
    SliceSlab slab() const { return m_slab; }
    // The crosshair in patient space (LPS mm): the slice shown is the one
    // nearest to it, its lines cross there.
    void setCrosshair(Vec3 point);

    SliceAxes axes() const { return m_axes; }
    // The slice shown (index along axes().normal, nearest to the
    // crosshair), -1 without a volume.
    int64_t sliceIndex() const;
    int64_t sliceCount() const;
    // Widget position (logical pixels) of a patient-space point in this
    // view's plane, and the patient-space point under a widget position.
    QPointF widgetPosition(Vec3 point) const;
    Vec3 pointAt(QPointF widgetPos) const;
    // What was drawn last: the slice through the window (Grayscale8, device pixels).
    QImage sliceImage() const { return m_image; }
    // The slice as shown, `scale` times its pixels a side: resliced again
    // from the volume at the finer pixel (not the shown image enlarged).
    QImage sliceImageAt(int scale) const;
    // The ruler's ends and length in mm (none when there is no ruler).
    std::optional<double> rulerMm() const;
    void clearRuler();
    QString edgeLetter(Qt::Edge edge) const;
    // The ruler's length as drawn ("36.0 mm"), for tests and automation.
    QString rulerText() const;
    // Zoom (Ctrl + wheel, about the cursor) and pan (middle drag); a double
    // click returns to the fitted slice.
    SliceNavigation navigation() const { return m_navigation; }
    // The crop box's outline in this slice (none: no crop); a left drag on
    // one of its edges moves that face (cropBoxDragged) instead of the crosshair.
    void setCropBox(std::optional<CropBox> box);
    // The crop box's outline as drawn (widget coordinates; empty where the
    // plane misses the box): a rectangle whose edges drag on the acquired
    // planes, the box's section on an oblique plane or one off the patient
    // axes (drawn, not dragged).
    QPolygonF cropOutline() const;
    void setNavigation(SliceNavigation navigation);
    // The three planes' turn off the acquisition axes (patient space, shared
    // by the views: ViewArea sets it on all three); the identity is the index
    // planes. The crosshair keeps its place on the screen.
    void setTilt(const Mat3& tilt);
    const Mat3& tilt() const { return m_tilt; }
    // Whether this view shows an oblique plane (a turn about its own normal
    // leaves it on its index plane).
    bool oblique() const { return m_oblique; }
    // The plane drawn (the index plane's frame when untilted).
    const SlicePlane& plane() const { return m_plane; }
    // The bottom-left annotation (the window, the plane's location along its
    // normal, the slab's or the acquisition's thickness), when shown.
    void setAnnotationsShown(bool shown);
    void setSliceThickness(double mm); // the acquisition's; 0: not known
    QStringList annotationLines() const;
    // Widget positions of the rotation handles: two on each crosshair line.
    std::vector<QPointF> rotationHandles() const;

  signals:
    void crosshairMoved(fovea::Vec3 point);
    // A right drag changed this view's window (the slices' own, not the 3-D TF's).
    void windowDragged(fovea::WindowLevel window);
    void cropBoxDragged(const fovea::CropBox& box);
    // A left drag on a rotation handle: the tilt the three planes should take.
    void tiltDragged(const fovea::Mat3& tilt);
    // The slab bar's Axes button: back to the acquisition axes.
    void resetTiltRequested();
    // The slab bar's Clip menu: a plane in the slice shown, keeping the side
    // its normal points to.
    void clipHereRequested(const fovea::CutPlane& plane);
    void rulerChanged();

  protected:
    void paintEvent(QPaintEvent* event) override;
    void resizeEvent(QResizeEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;
    void mouseDoubleClickEvent(QMouseEvent* event) override;
    void keyPressEvent(QKeyEvent* event) override;

  private:
    SliceViewport logicalViewport() const;
    void refit();
    void renderImage();
    void moveCrosshairTo(QPointF widgetPos);
    QSize devicePixels() const;
    void pageBy(int steps);
    void drawCrosshair(QPainter& painter) const;
    // Screen directions of the lines where the other two planes cut this one.
    std::array<QPointF, 2> crosshairDirections() const;
    double handleDistance() const;
    double depthOfCrosshair() const;
    QString captionText() const;
    void drawLetters(QPainter& painter) const;
    void drawScaleBar(QPainter& painter) const;
    void drawRuler(QPainter& painter) const;
    void drawCropOutline(QPainter& painter) const;
    std::optional<CropFace> cropFaceAt(QPointF widgetPos) const;
    void drawCaption(QPainter& painter) const;
    QWidget* buildSlabBar();
    QToolButton* buildClipButton(QWidget* bar);
    QToolButton* buildAxesButton(QWidget* bar);
    // The plane of the slice shown, its normal along (side > 0) or against the view's normal.
    std::optional<CutPlane> planeShown(double side) const;
    void placeSlabBar();

    SliceOrientation m_orientation;
    std::shared_ptr<const Volume> m_volume;
    VolumeGeometry m_geometry;
    SliceAxes m_axes;
    SliceViewport m_fitted;   // device pixels: the whole slice, centred
    SliceViewport m_viewport; // device pixels: m_fitted navigated
    SliceNavigation m_navigation;
    Mat3 m_tilt;
    SlicePlane m_plane;
    bool m_oblique = false;
    bool m_annotations = true;
    double m_sliceThicknessMm = 0;
    QToolButton* m_axesButton = nullptr;
    // A handle drag: the pointer's angle about the crosshair at the press, and the tilt then.
    std::optional<double> m_turnFrom;
    Mat3 m_tiltAtPress;
    double m_imageDepth = 0; // the tilted plane's depth drawn last
    // A middle (pan) or right (window) drag: where it started, and the window then.
    std::optional<QPointF> m_panFrom, m_windowFrom;
    SliceNavigation m_navigationAtPress;
    std::optional<CropBox> m_crop;
    std::optional<CropFace> m_cropDrag; // the face a left drag moves
    WindowLevel m_windowAtPress;
    WindowLevel m_window;
    SliceInterpolation m_interpolation = SliceInterpolation::Linear;
    SliceSlab m_slab;
    QWidget* m_slabBar = nullptr;
    QDoubleSpinBox* m_slabThickness = nullptr;
    QComboBox* m_slabMode = nullptr;
    Vec3 m_crosshair;
    QImage m_image;
    bool m_imageDirty = true;
    int64_t m_imageSlice = -1;
    std::optional<Vec3> m_rulerFrom, m_rulerTo; // patient space
    bool m_measuring = false;
    bool m_dragging = false;
};

} // namespace fovea
