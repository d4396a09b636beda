#include "GradientOpacityEditor.h"

#include "Scene.h"
#include "WidgetNames.h"

#include <QHBoxLayout>
#include <QHeaderView>
#include <QJsonArray>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QTableWidget>
#include <QVBoxLayout>

#include <cmath>

namespace fovea {

GradientOpacityEditor::GradientOpacityEditor(QWidget* parent) : QGroupBox(tr("Gradient opacity"), parent) {
    named(this, "gradientOpacityGroup");
    auto* layout = new QVBoxLayout(this);
    m_table = named(new QTableWidget(0, 2, this), "gradientOpacityTable");
    m_table->setHorizontalHeaderLabels({tr("Gradient (per mm)"), tr("Opacity factor")});
    m_table->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
    m_table->verticalHeader()->hide();
    m_table->setMaximumHeight(120);
    m_table->setToolTip(tr("No points: off. Each sample's opacity is multiplied by the factor at its gradient."));
    layout->addWidget(m_table);
    auto* buttons = new QHBoxLayout;
    auto* add = named(new QPushButton(tr("Add point"), this), "gradientOpacityAddButton");
    auto* remove = named(new QPushButton(tr("Remove point"), this), "gradientOpacityRemoveButton");
    buttons->addWidget(add);
    buttons->addWidget(remove);
    layout->addLayout(buttons);
    m_error = named(new QLabel(this), "gradientOpacityErrorLabel");
    m_error->setWordWrap(true);
    m_error->setStyleSheet(QStringLiteral("color: #c62828;"));
    m_error->hide();
    layout->addWidget(m_error);
    connect(m_table, &QTableWidget::cellChanged, this, &GradientOpacityEditor::onEdited);
    connect(add, &QPushButton::clicked, this, [this] {
        auto points = m_points; // a larger gradient after the last point, fully kept
        points.emplace_back(points.empty() ? 0.0 : points.back().first + 100, 1.0);
        fill(points);
        onEdited();
    });
    connect(remove, &QPushButton::clicked, this, [this] {
        if (m_table->rowCount() == 0)
            return;
        m_table->removeRow(m_table->currentRow() >= 0 ? m_table->currentRow() : m_table->rowCount() - 1);
        onEdited();
    });
}

void GradientOpacityEditor::setPoints(const std::vector<std::pair<double, double>>& points) {
    m_points = points;
    fill(points);
    m_error->clear();
    m_error->hide();
}

void GradientOpacityEditor::fill(const std::vector<std::pair<double, double>>& points) {
    const QSignalBlocker block(m_table);
    m_table->setRowCount(int(points.size()));
    for (int r = 0; r < int(points.size()); ++r) {
        m_table->setItem(r, 0, new QTableWidgetItem(QString::number(points[size_t(r)].first, 'g', 10)));
        m_table->setItem(r, 1, new QTableWidgetItem(QString::number(points[size_t(r)].second, 'g', 10)));
    }
}

// The scene file's own check (gradientOpacityFromJson) judges the table.
void GradientOpacityEditor::onEdited() {
    QJsonArray rows;
    bool numeric = true;
    for (int r = 0; r < m_table->rowCount(); ++r) {
        QJsonArray row;
        for (int c = 0; c < 2; ++c) {
            const QTableWidgetItem* item = m_table->item(r, c);
            bool ok = false;
            const double v = item ? item->text().trimmed().toDouble(&ok) : 0;
            numeric = numeric && ok && std::isfinite(v);
            row.append(v);
        }
        rows.append(row);
    }
    try {
        if (!numeric)
            throw SceneError(tr("every gradient-opacity cell must be a number").toStdString());
        m_points = gradientOpacityFromJson(rows, "gradient_opacity");
    } catch (const SceneError& e) {
        m_error->setText(QString::fromUtf8(e.what()));
        m_error->show();
        return;
    }
    m_error->clear();
    m_error->hide();
    emit pointsChanged();
}

} // namespace fovea
