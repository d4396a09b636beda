#pragma once

#include "TransferFunction.h"
#include "VolumeHistogram.h"

#include <QWidget>

namespace fovea {

// The primary transfer function drawn over the volume's histogram (log
// counts): the opacity points joined by lines above, the colour as a
// gradient strip below with its stops marked. Drag a point (or a stop) to
// move it between its neighbours; double-click empty space to add one,
// right-click one to remove it (two stay at least); double-click a stop
// to pick its colour. Edits emit `edited`; setters never emit.
class TransferFunctionEditor : public QWidget {
    Q_OBJECT
  public:
    explicit TransferFunctionEditor(QWidget* parent = nullptr);

    void setTransferFunction(const TransferFunction& tf);
    const TransferFunction& transferFunction() const { return m_tf; }
    // The histogram also sets the value range shown (the volume's range).
    void setHistogram(VolumeHistogram histogram);
    const VolumeHistogram& histogram() const { return m_histogram; }
    // Where opacity point i is drawn, in widget coordinates (tests).
    QPointF opacityPointPosition(int index) const;

    QSize sizeHint() const override { return {300, 180}; }
    QSize minimumSizeHint() const override { return {160, 110}; }

  signals:
    void edited(const fovea::TransferFunction& tf);

  protected:
    void paintEvent(QPaintEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void mouseDoubleClickEvent(QMouseEvent* event) override;

  private:
    enum class Part { None, Opacity, Color };
    struct Hit {
        Part part = Part::None;
        int index = -1;
    };
    QRectF plotArea() const;
    QRectF colorStrip() const;
    double valueAtX(double x) const;
    double xOfValue(double value) const;
    double yOfOpacity(double opacity) const;
    double opacityAtY(double y) const;
    std::pair<double, double> shownRange() const;
    Hit hitAt(QPointF p) const;
    void moveTo(const Hit& hit, QPointF p);
    void commit(std::vector<TransferFunction::OpacityPoint> opacity, std::vector<TransferFunction::ColorPoint> color);
    void paintHistogram(class QPainter& painter) const;

    TransferFunction m_tf;
    VolumeHistogram m_histogram;
    Hit m_drag;
};

} // namespace fovea
