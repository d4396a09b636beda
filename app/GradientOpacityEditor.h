#pragma once

#include <QGroupBox>

#include <utility>
#include <vector>

class QLabel;
class QTableWidget;

namespace fovea {

// The Rendering dock's gradient opacity (VTK's): [gradient per mm, opacity
// factor] rows, none meaning off. It stands apart from the Shading group,
// since it applies whether or not the colours are lit. A table that breaks
// the scene file's rules is refused with a message and nothing is emitted;
// setPoints never emits.
class GradientOpacityEditor : public QGroupBox {
    Q_OBJECT
  public:
    explicit GradientOpacityEditor(QWidget* parent = nullptr);
    const std::vector<std::pair<double, double>>& points() const { return m_points; }
    void setPoints(const std::vector<std::pair<double, double>>& points);

  signals:
    void pointsChanged();

  private:
    void fill(const std::vector<std::pair<double, double>>& points);
    void onEdited();

    std::vector<std::pair<double, double>> m_points; // the last valid table
    QTableWidget* m_table;
    QLabel* m_error;
};

} // namespace fovea
