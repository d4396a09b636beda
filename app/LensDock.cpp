#include "LensDock.h"

#include "BlendCombo.h"
#include "Scene.h"
#include "PresetFile.h"
#include "WidgetNames.h"

#include <QCheckBox>
#include <QComboBox>
#include <QFile>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QTabWidget>
#include <QTableWidget>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace fovea {
namespace {

// The scene file's bounds on TF values and points (TransferFunction::fromJson),
// so a lens the dock accepts also saves and loads.
constexpr double Unbounded = 1e30;
constexpr int MaxPoints = 4096;
// Enough digits that a TF read back from the table is the TF that filled it.
constexpr int CellPrecision = 10;
// Where a point added after the last one goes.
constexpr double AddedPointSpacing = 100;

struct Column {
    QString title;
    double lo, hi;
};

const std::vector<Column>& opacityColumns() {
    static const std::vector<Column> columns{{QObject::tr("Value (HU)"), -Unbounded, Unbounded},
                                             {QObject::tr("Opacity"), 0, 1}};
    return columns;
}

const std::vector<Column>& colorColumns() {
    static const std::vector<Column> columns{{QObject::tr("Value (HU)"), -Unbounded, Unbounded},
                                             {QObject::tr("Red"), 0, 1},
                                             {QObject::tr("Green"), 0, 1},
                                             {QObject::tr("Blue"), 0, 1}};
    return columns;
}

QString cellText(double v) { return QString::number(v, 'g', CellPrecision); }

QTableWidget* makeTable(QWidget* parent, const QString& name, const std::vector<Column>& columns) {
    auto* table = named(new QTableWidget(0, int(columns.size()), parent), name);
    QStringList titles;
    for (const Column& c : columns)
        titles << c.title;
    table->setHorizontalHeaderLabels(titles);
    table->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
    table->verticalHeader()->setVisible(false);
    return table;
}

void setRow(QTableWidget* table, int row, const std::vector<double>& numbers) {
    for (size_t c = 0; c < numbers.size(); ++c)
        table->setItem(row, int(c), new QTableWidgetItem(cellText(numbers[c])));
}

// Every row of TABLE as numbers within their columns' ranges; nothing, and
// *error in plain words, at the first cell that is not.
std::optional<std::vector<std::vector<double>>> readRows(const QTableWidget& table, const QString& what,
                                                         const std::vector<Column>& columns, QString* error) {
    std::vector<std::vector<double>> rows;
    for (int r = 0; r < table.rowCount(); ++r) {
        std::vector<double>& row = rows.emplace_back();
        for (size_t c = 0; c < columns.size(); ++c) {
            const QTableWidgetItem* item = table.item(r, int(c));
            const QString text = item ? item->text().trimmed() : QString();
            bool ok = false;
            const double v = text.toDouble(&ok);
            const Column& col = columns[c];
            if (!ok || !std::isfinite(v) || v < col.lo || v > col.hi) {
                const QString range = std::isfinite(col.lo)
                                          ? QObject::tr("a number from %1 to %2").arg(col.lo).arg(col.hi)
                                          : QObject::tr("a number");
                *error = QObject::tr("%1 point %2, %3: '%4' is not %5.")
                             .arg(what)
                             .arg(r + 1)
                             .arg(col.title.toLower(), text, range);
                return std::nullopt;
            }
            row.push_back(v);
        }
    }
    if (rows.empty()) {
        *error = QObject::tr("The lens needs at least one %1 point.").arg(what.toLower());
        return std::nullopt;
    }
    return rows;
}

std::optional<TransferFunction> readTables(const QTableWidget& opacity, const QTableWidget& color, QString* error) {
    const auto a = readRows(opacity, QObject::tr("Opacity"), opacityColumns(), error);
    if (!a)
        return std::nullopt;
    const auto c = readRows(color, QObject::tr("Colour"), colorColumns(), error);
    if (!c)
        return std::nullopt;
    std::vector<TransferFunction::OpacityPoint> opacityPoints;
    for (const auto& row : *a)
        opacityPoints.push_back({row[0], row[1]});
    std::vector<TransferFunction::ColorPoint> colorPoints;
    for (const auto& row : *c)
        colorPoints.push_back({row[0], {row[1], row[2], row[3]}});
    return TransferFunction(std::move(opacityPoints), std::move(colorPoints));
}

// The rows the user picked: the selected cells' rows, else the current row.
std::set<int, std::greater<>> pickedRows(const QTableWidget& table) {
    std::set<int, std::greater<>> rows;
    for (const QTableWidgetItem* item : table.selectedItems())
        rows.insert(item->row());
    if (rows.empty() && table.currentRow() >= 0)
        rows.insert(table.currentRow());
    return rows;
}

// A value between the picked point and the next one, so a new point splits
// a segment (after the last point: a little beyond it).
double valueForNewPoint(const QTableWidget& table, const std::vector<double>& sortedValues) {
    const int row = table.currentRow() >= 0 ? table.currentRow() : table.rowCount() - 1;
    bool ok = false;
    const QTableWidgetItem* item = row >= 0 ? table.item(row, 0) : nullptr;
    double v = item ? item->text().toDouble(&ok) : 0.0;
    if (!ok || !std::isfinite(v))
        v = sortedValues.empty() ? 0.0 : sortedValues.back();
    const auto next = std::upper_bound(sortedValues.begin(), sortedValues.end(), v);
    return next == sortedValues.end() ? v + AddedPointSpacing : 0.5 * (v + *next);
}

} // namespace

QList<LensPreset> lensPresets() {
    QList<LensPreset> presets;
    for (const QJsonValue& v : readPresetFile("lens")) {
        const QJsonObject o = v.toObject();
        QString error;
        auto tf = TransferFunction::fromJson(o["tf"], &error);
        std::optional<Shading> shading;
        try {
            if (o.contains("shading"))
                shading = shadingFromJson(o["shading"], "shading");
        } catch (const SceneError& e) {
            tf.reset();
            error = QString::fromUtf8(e.what());
        }
        if (tf)
            presets.append({o["name"].toString(), *tf, shading});
        else
            qWarning("lens preset '%s' skipped: %s", qPrintable(o["name"].toString()), qPrintable(error));
    }
    return presets;
}

LensDock::LensDock(QWidget* parent) : QDockWidget(tr("Lens"), parent), m_presetList(lensPresets()) {
    named(this, "lensDock");
    auto* body = new QWidget(this);
    auto* form = new QFormLayout(body);
    m_enabled = named(new QCheckBox(tr("Show the lens TF inside the ROI"), body), "lensEnabledCheckBox");
    m_presets = named(new QComboBox(body), "lensPresetCombo");
    m_presets->addItem(tr("Custom"));
    for (const LensPreset& p : m_presetList)
        m_presets->addItem(p.name);
    // A MIP lens over a composite view shows the vessels inside the ROI
    // in the anatomy around them.
    m_blend = makeBlendCombo(body, "lensBlendCombo", true);
    m_error = named(new QLabel(body), "lensErrorLabel");
    m_error->setWordWrap(true);
    m_error->setStyleSheet(QStringLiteral("color: #c62828;"));
    form->addRow(m_enabled);
    form->addRow(tr("Preset"), m_presets);
    form->addRow(tr("Blend"), m_blend);
    form->addRow(buildEditor(body));
    form->addRow(m_error);
    setWidget(body);
    fillTables(m_presetList.isEmpty() ? TransferFunction() : m_presetList.first().tf);
    showError({});
    showMatchingPreset();
    connectControls();
}

QWidget* LensDock::buildEditor(QWidget* parent) {
    auto* editor = new QWidget(parent);
    auto* layout = new QVBoxLayout(editor);
    layout->setContentsMargins(0, 0, 0, 0);
    m_tabs = named(new QTabWidget(editor), "lensTableTabs");
    m_opacity = makeTable(m_tabs, "lensOpacityTable", opacityColumns());
    m_color = makeTable(m_tabs, "lensColorTable", colorColumns());
    m_tabs->addTab(m_opacity, tr("Opacity"));
    m_tabs->addTab(m_color, tr("Colour"));
    auto* buttons = new QHBoxLayout;
    m_add = named(new QPushButton(tr("Add point"), editor), "lensAddPointButton");
    m_remove = named(new QPushButton(tr("Remove point"), editor), "lensRemovePointButton");
    m_add->setToolTip(tr("Adds a point after the selected one, in the table shown"));
    m_remove->setToolTip(tr("Removes the selected points from the table shown"));
    buttons->addWidget(m_add);
    buttons->addWidget(m_remove);
    buttons->addStretch();
    layout->addWidget(m_tabs);
    layout->addLayout(buttons);
    return editor;
}

void LensDock::connectControls() {
    connect(m_enabled, &QCheckBox::toggled, this, &LensDock::emitLens);
    connect(m_blend, &QComboBox::currentIndexChanged, this, [this] {
        if (m_enabled->isChecked())
            emitLens();
    });
    // currentIndexChanged, not activated: automation that sets the index counts
    // as a choice too (the dock itself changes it under a QSignalBlocker).
    connect(m_presets, &QComboBox::currentIndexChanged, this, &LensDock::applyPreset);
    connect(m_opacity, &QTableWidget::itemChanged, this, &LensDock::onTableEdited);
    connect(m_color, &QTableWidget::itemChanged, this, &LensDock::onTableEdited);
    connect(m_add, &QPushButton::clicked, this, &LensDock::addPoint);
    connect(m_remove, &QPushButton::clicked, this, &LensDock::removePoints);
}

std::optional<TransferFunction> LensDock::lens() const {
    if (!m_enabled->isChecked())
        return std::nullopt;
    return m_tf;
}

void LensDock::setLens(std::optional<TransferFunction> tf) {
    const QSignalBlocker blocker(m_enabled);
    m_enabled->setChecked(tf.has_value());
    if (!tf)
        return;
    fillTables(*tf);
    showError({});
    showMatchingPreset();
}

void LensDock::offerStartingTransferFunction(const TransferFunction& tf) {
    if (m_enabled->isChecked())
        return;
    fillTables(tf);
    showError({});
    showMatchingPreset();
}

QString LensDock::errorText() const { return m_error->text(); }

void LensDock::fillTables(const TransferFunction& tf) {
    const QSignalBlocker a(m_opacity), b(m_color);
    m_opacity->setRowCount(int(tf.opacityPoints().size()));
    for (int r = 0; r < m_opacity->rowCount(); ++r) {
        const auto& p = tf.opacityPoints()[size_t(r)];
        setRow(m_opacity, r, {p.value, p.opacity});
    }
    m_color->setRowCount(int(tf.colorPoints().size()));
    for (int r = 0; r < m_color->rowCount(); ++r) {
        const auto& p = tf.colorPoints()[size_t(r)];
        setRow(m_color, r, {p.value, p.color.r, p.color.g, p.color.b});
    }
    m_tf = tf;
}

void LensDock::applyPreset(int index) {
    if (index <= 0 || index > m_presetList.size())
        return; // "Custom" is what the tables hold
    fillTables(m_presetList[index - 1].tf);
    m_shading = m_presetList[index - 1].shading;
    showError({});
    const QSignalBlocker blocker(m_enabled);
    m_enabled->setChecked(true);
    emitLens();
}

void LensDock::onTableEdited() {
    QString error;
    const std::optional<TransferFunction> tf = readTables(*m_opacity, *m_color, &error);
    if (!tf) {
        showError(error);
        return;
    }
    m_tf = *tf;
    showError({});
    showMatchingPreset();
    if (m_enabled->isChecked())
        emitLens();
}

QTableWidget* LensDock::currentTable() const { return m_tabs->currentIndex() == 1 ? m_color : m_opacity; }

void LensDock::addPoint() {
    QTableWidget* table = currentTable();
    if (table->rowCount() >= MaxPoints)
        return;
    std::vector<double> values;
    if (table == m_opacity)
        for (const auto& p : m_tf.opacityPoints())
            values.push_back(p.value);
    else
        for (const auto& p : m_tf.colorPoints())
            values.push_back(p.value);
    // The new point lies on the current curve: the lens looks the same
    // until the user moves it.
    const double v = valueForNewPoint(*table, values);
    const int row = table->currentRow() >= 0 ? table->currentRow() + 1 : table->rowCount();
    {
        const QSignalBlocker blocker(table);
        table->insertRow(row);
        const Rgb c = m_tf.colorAt(v);
        setRow(table, row, table == m_opacity ? std::vector<double>{v, m_tf.opacityAt(v)}
                                              : std::vector<double>{v, c.r, c.g, c.b});
    }
    table->setCurrentCell(row, 0);
    onTableEdited();
}

void LensDock::removePoints() {
    QTableWidget* table = currentTable();
    const auto rows = pickedRows(*table);
    if (rows.empty()) {
        showError(tr("Select the points to remove first."));
        return;
    }
    if (int(rows.size()) >= table->rowCount()) {
        showError(tr("The lens needs at least one %1 point: keep one row.")
                      .arg(table == m_opacity ? tr("opacity") : tr("colour")));
        return;
    }
    {
        const QSignalBlocker blocker(table);
        for (int row : rows) // descending, so the indices left stay right
            table->removeRow(row);
    }
    onTableEdited();
}

void LensDock::showError(const QString& message) {
    m_error->setText(message);
    m_error->setVisible(!message.isEmpty());
}

void LensDock::showMatchingPreset() {
    const QSignalBlocker blocker(m_presets);
    int match = 0; // "Custom"
    for (int i = 0; i < m_presetList.size() && match == 0; ++i)
        if (m_presetList[i].tf == m_tf)
            match = i + 1;
    m_presets->setCurrentIndex(match);
}

std::optional<Blend> LensDock::lensBlend() const { return chosenBlend(*m_blend); }

void LensDock::setLensBlend(std::optional<Blend> blend) { showBlend(*m_blend, blend); }

void LensDock::emitLens() { emit lensChanged(lens()); }

} // namespace fovea
