#include "TransferFunctionEditor.h"

#include <QColorDialog>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>

#include <algorithm>
#include <cmath>

namespace fovea {
namespace {

constexpr double Margin = 8;
constexpr double StripHeight = 18;
constexpr double Grab = 7; // pixels from a point that pick it up
constexpr int MinimumPoints = 2;

QColor toColor(Rgb c) { return QColor::fromRgbF(float(c.r), float(c.g), float(c.b)); }

} // namespace

TransferFunctionEditor::TransferFunctionEditor(QWidget* parent) : QWidget(parent) {
    setMouseTracking(false);
    setToolTip(tr("Drag a point to move it; double-click to add one, right-click to remove it. "
                  "In the colour strip, double-click a stop to choose its colour."));
}

void TransferFunctionEditor::setTransferFunction(const TransferFunction& tf) {
    m_tf = tf;
    update();
}

void TransferFunctionEditor::setHistogram(VolumeHistogram histogram) {
    m_histogram = std::move(histogram);
    update();
}

std::pair<double, double> TransferFunctionEditor::shownRange() const {
    if (!m_histogram.counts.empty() && m_histogram.maxValue > m_histogram.minValue)
        return {m_histogram.minValue, m_histogram.maxValue};
    const auto& o = m_tf.opacityPoints();
    const double lo = o.front().value, hi = o.back().value;
    return hi > lo ? std::pair{lo, hi} : std::pair{lo - 1, lo + 1};
}

QRectF TransferFunctionEditor::plotArea() const {
    return QRectF(Margin, Margin, width() - 2 * Margin, height() - 3 * Margin - StripHeight);
}

QRectF TransferFunctionEditor::colorStrip() const {
    const QRectF plot = plotArea();
    return QRectF(plot.left(), plot.bottom() + Margin, plot.width(), StripHeight);
}

double TransferFunctionEditor::xOfValue(double value) const {
    const auto [lo, hi] = shownRange();
    const QRectF plot = plotArea();
    return plot.left() + std::clamp((value - lo) / (hi - lo), 0.0, 1.0) * plot.width();
}

double TransferFunctionEditor::valueAtX(double x) const {
    const auto [lo, hi] = shownRange();
    const QRectF plot = plotArea();
    return lo + std::clamp((x - plot.left()) / plot.width(), 0.0, 1.0) * (hi - lo);
}

double TransferFunctionEditor::yOfOpacity(double opacity) const {
    const QRectF plot = plotArea();
    return plot.bottom() - std::clamp(opacity, 0.0, 1.0) * plot.height();
}

double TransferFunctionEditor::opacityAtY(double y) const {
    const QRectF plot = plotArea();
    return std::clamp((plot.bottom() - y) / plot.height(), 0.0, 1.0);
}

QPointF TransferFunctionEditor::opacityPointPosition(int index) const {
    const auto& p = m_tf.opacityPoints().at(size_t(index));
    return {xOfValue(p.value), yOfOpacity(p.opacity)};
}

void TransferFunctionEditor::paintHistogram(QPainter& painter) const {
    if (m_histogram.counts.empty())
        return;
    const QRectF plot = plotArea();
    const double top = std::log1p(double(*std::max_element(m_histogram.counts.begin(), m_histogram.counts.end())));
    const double w = plot.width() / double(m_histogram.counts.size());
    for (size_t b = 0; b < m_histogram.counts.size(); ++b) {
        const double h = top > 0 ? std::log1p(double(m_histogram.counts[b])) / top * plot.height() : 0;
        painter.fillRect(QRectF(plot.left() + double(b) * w, plot.bottom() - h, std::max(w, 1.0), h),
                         QColor(120, 130, 150));
    }
}

void TransferFunctionEditor::paintEvent(QPaintEvent*) {
    QPainter painter(this);
    painter.fillRect(rect(), QColor(30, 32, 38));
    const QRectF plot = plotArea();
    painter.fillRect(plot, QColor(45, 48, 56));
    paintHistogram(painter);
    painter.setRenderHint(QPainter::Antialiasing);
    QPainterPath line;
    const auto& opacity = m_tf.opacityPoints();
    for (size_t i = 0; i < opacity.size(); ++i) {
        const QPointF p = opacityPointPosition(int(i));
        i == 0 ? line.moveTo(p) : line.lineTo(p);
    }
    painter.setPen(QPen(QColor(255, 220, 120), 1.5));
    painter.drawPath(line);
    for (size_t i = 0; i < opacity.size(); ++i) {
        painter.setBrush(toColor(m_tf.colorAt(opacity[i].value)));
        painter.drawEllipse(opacityPointPosition(int(i)), 4.5, 4.5);
    }
    const QRectF strip = colorStrip();
    for (int x = 0; x < int(strip.width()); ++x)
        painter.fillRect(QRectF(strip.left() + x, strip.top(), 1, strip.height()),
                         toColor(m_tf.colorAt(valueAtX(strip.left() + x + 0.5))));
    painter.setPen(QPen(Qt::white, 1));
    for (const auto& c : m_tf.colorPoints()) {
        const double x = xOfValue(c.value);
        painter.setBrush(toColor(c.color));
        const QPointF tri[] = {{x, strip.top() + 4}, {x - 5, strip.bottom()}, {x + 5, strip.bottom()}};
        painter.drawPolygon(tri, 3);
    }
    const auto [lo, hi] = shownRange();
    painter.setPen(QColor(200, 200, 200));
    painter.drawText(QRectF(plot.left() + 2, plot.top() + 2, plot.width() - 4, 14), Qt::AlignLeft,
                     QString::number(lo, 'f', 0));
    painter.drawText(QRectF(plot.left() + 2, plot.top() + 2, plot.width() - 4, 14), Qt::AlignRight,
                     QString::number(hi, 'f', 0));
}

TransferFunctionEditor::Hit TransferFunctionEditor::hitAt(QPointF p) const {
    Hit best;
    double nearest = Grab;
    if (colorStrip().adjusted(0, -4, 0, 4).contains(p)) {
        const auto& color = m_tf.colorPoints();
        for (size_t i = 0; i < color.size(); ++i)
            if (const double d = std::abs(xOfValue(color[i].value) - p.x()); d <= nearest) {
                nearest = d;
                best = {Part::Color, int(i)};
            }
        return best;
    }
    for (size_t i = 0; i < m_tf.opacityPoints().size(); ++i) {
        const QPointF q = opacityPointPosition(int(i));
        if (const double d = std::hypot(q.x() - p.x(), q.y() - p.y()); d <= nearest) {
            nearest = d;
            best = {Part::Opacity, int(i)};
        }
    }
    return best;
}

// A point moves between its neighbours (values stay in order); the ends of
// the value range move only in opacity, so the TF keeps covering it.
void TransferFunctionEditor::moveTo(const Hit& hit, QPointF p) {
    auto opacity = m_tf.opacityPoints();
    auto color = m_tf.colorPoints();
    auto between = [&](auto& points, int i, double value) {
        const size_t n = points.size();
        if (i == 0 || size_t(i) + 1 == n)
            return points[size_t(i)].value;
        const double lo = points[size_t(i) - 1].value, hi = points[size_t(i) + 1].value;
        return std::clamp(value, std::nextafter(lo, hi), std::nextafter(hi, lo));
    };
    const double value = valueAtX(p.x());
    if (hit.part == Part::Opacity) {
        opacity[size_t(hit.index)].value = between(opacity, hit.index, value);
        opacity[size_t(hit.index)].opacity = opacityAtY(p.y());
    } else if (hit.part == Part::Color) {
        color[size_t(hit.index)].value = between(color, hit.index, value);
    }
    commit(std::move(opacity), std::move(color));
}

void TransferFunctionEditor::commit(std::vector<TransferFunction::OpacityPoint> opacity,
                                    std::vector<TransferFunction::ColorPoint> color) {
    TransferFunction next(std::move(opacity), std::move(color));
    if (next == m_tf)
        return;
    m_tf = std::move(next);
    update();
    emit edited(m_tf);
}

void TransferFunctionEditor::mousePressEvent(QMouseEvent* event) {
    const Hit hit = hitAt(event->position());
    if (event->button() == Qt::RightButton && hit.part != Part::None) {
        auto opacity = m_tf.opacityPoints();
        auto color = m_tf.colorPoints();
        if (hit.part == Part::Opacity && opacity.size() > MinimumPoints)
            opacity.erase(opacity.begin() + hit.index);
        else if (hit.part == Part::Color && color.size() > MinimumPoints)
            color.erase(color.begin() + hit.index);
        commit(std::move(opacity), std::move(color));
        return;
    }
    if (event->button() == Qt::LeftButton)
        m_drag = hit;
}

void TransferFunctionEditor::mouseMoveEvent(QMouseEvent* event) {
    if (m_drag.part != Part::None)
        moveTo(m_drag, event->position());
}

void TransferFunctionEditor::mouseReleaseEvent(QMouseEvent* event) {
    if (m_drag.part != Part::None)
        moveTo(m_drag, event->position());
    m_drag = {};
}

void TransferFunctionEditor::mouseDoubleClickEvent(QMouseEvent* event) {
    const QPointF p = event->position();
    const Hit hit = hitAt(p);
    auto opacity = m_tf.opacityPoints();
    auto color = m_tf.colorPoints();
    const double value = valueAtX(p.x());
    if (hit.part == Part::Color) {
        const Rgb c = color[size_t(hit.index)].color;
        const QColor picked = QColorDialog::getColor(toColor(c), this, tr("Colour at %1").arg(color[size_t(hit.index)].value));
        if (!picked.isValid())
            return;
        color[size_t(hit.index)].color = {picked.redF(), picked.greenF(), picked.blueF()};
    } else if (hit.part == Part::None && colorStrip().contains(p)) {
        color.push_back({value, m_tf.colorAt(value)});
    } else if (hit.part == Part::None && plotArea().contains(p)) {
        opacity.push_back({value, opacityAtY(p.y())});
    } else {
        return;
    }
    commit(std::move(opacity), std::move(color)); // the constructor sorts by value
}

} // namespace fovea
