#include "CutDock.h"

#include "WidgetNames.h"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QSignalBlocker>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

namespace fovea {
namespace {

const char* const AxisNames[] = {"X", "Y", "Z"};
// LPS: +x is the patient's left, +y posterior, +z superior.
const char* const AxisLabels[] = {"Right → left", "Anterior → posterior", "Inferior → superior"};

constexpr double MaxFaceMm = 1e5;

QString mm(double v) { return QString::number(v, 'f', 1); }

QString planeText(const CutPlane& p) {
    const Vec3 n = normalized(p.normal);
    return QStringLiteral("(%1, %2, %3) mm, keeps (%4, %5, %6)")
        .arg(mm(p.origin.x), mm(p.origin.y), mm(p.origin.z))
        .arg(n.x, 0, 'f', 2)
        .arg(n.y, 0, 'f', 2)
        .arg(n.z, 0, 'f', 2);
}

} // namespace

CutDock::CutDock(QWidget* parent) : QDockWidget(tr("Cut"), parent) {
    named(this, "cutDock");
    auto* body = new QWidget(this);
    auto* layout = new QVBoxLayout(body);
    layout->addWidget(buildCropGroup());
    layout->addWidget(buildPlaneGroup());
    m_handles = named(new QCheckBox(tr("Handles in the 3-D view")), "cutHandlesCheckBox");
    m_handles->setChecked(true);
    m_handles->setToolTip(tr("Drag a face's handle to move it; a plane's centre to move it along its normal, "
                             "its tip to turn it"));
    connect(m_handles, &QCheckBox::toggled, this, &CutDock::handlesShownChanged);
    layout->addWidget(m_handles);
    layout->addStretch(1);
    setWidget(body);
    showBox(m_bounds);
}

QGroupBox* CutDock::buildCropGroup() {
    m_crop = named(new QGroupBox(tr("Crop box")), "cropGroup");
    m_crop->setCheckable(true);
    m_crop->setChecked(false);
    m_crop->setToolTip(tr("Show only the inside of an axis-aligned box (patient mm, LPS)"));
    auto* form = new QFormLayout(m_crop);
    for (int a = 0; a < 3; ++a) {
        auto* row = new QHBoxLayout;
        for (bool high : {false, true}) {
            auto* box = named(new QDoubleSpinBox(m_crop),
                              QStringLiteral("crop%1%2SpinBox").arg(high ? "Max" : "Min", AxisNames[a]));
            box->setRange(-MaxFaceMm, MaxFaceMm); // a scene's box may reach past the volume
            box->setDecimals(2);
            box->setSuffix(tr(" mm"));
            box->setKeyboardTracking(false);
            (high ? m_hi : m_lo)[size_t(a)] = box;
            row->addWidget(box);
            connect(box, &QDoubleSpinBox::valueChanged, this, [this, a, high](double v) {
                // A face dragged past its opposite pushes it along.
                QDoubleSpinBox* other = (high ? m_lo : m_hi)[size_t(a)];
                if (high ? v < other->value() : v > other->value()) {
                    const QSignalBlocker block(other);
                    other->setValue(v);
                }
                changed();
            });
        }
        form->addRow(tr(AxisLabels[a]), row);
    }
    auto* reset = named(new QPushButton(tr("Reset to the volume")), "cropResetButton");
    connect(reset, &QPushButton::clicked, this, [this] {
        showBox(m_bounds);
        changed();
    });
    m_size = named(new QLabel, "cropSizeLabel");
    form->addRow(reset);
    form->addRow(m_size);
    connect(m_crop, &QGroupBox::toggled, this, &CutDock::changed);
    return m_crop;
}

QGroupBox* CutDock::buildPlaneGroup() {
    auto* group = named(new QGroupBox(tr("Clip planes")), "clipPlaneGroup");
    auto* layout = new QVBoxLayout(group);
    m_planeList = named(new QListWidget(group), "clipPlaneList");
    m_planeList->setToolTip(tr("Each plane keeps the side its normal points to; untick to turn it off"));
    layout->addWidget(m_planeList);
    auto* offsetForm = new QFormLayout;
    m_offset = named(new QDoubleSpinBox(group), "clipPlaneOffsetSpinBox");
    m_offset->setRange(-MaxFaceMm, MaxFaceMm);
    m_offset->setDecimals(1);
    m_offset->setSuffix(tr(" mm"));
    m_offset->setKeyboardTracking(false);
    m_offset->setToolTip(tr("The selected plane's distance from the volume's centre along its normal"));
    offsetForm->addRow(tr("Position"), m_offset);
    layout->addLayout(offsetForm);
    auto* buttons = new QHBoxLayout;
    m_add = named(new QPushButton(tr("Add")), "addClipPlaneButton");
    m_add->setToolTip(tr("A plane through the crosshair facing the camera: cuts away what is in front"));
    m_flip = named(new QPushButton(tr("Flip")), "flipClipPlaneButton");
    m_remove = named(new QPushButton(tr("Remove")), "removeClipPlaneButton");
    for (QPushButton* b : {m_add, m_flip, m_remove})
        buttons->addWidget(b);
    layout->addLayout(buttons);

    connect(m_add, &QPushButton::clicked, this, &CutDock::addPlaneRequested);
    connect(m_flip, &QPushButton::clicked, this, [this] {
        const int row = m_planeList->currentRow();
        if (row < 0 || row >= int(m_planes.size()))
            return;
        m_planes[size_t(row)].plane.normal = -1.0 * m_planes[size_t(row)].plane.normal;
        showPlanes();
        changed();
    });
    connect(m_remove, &QPushButton::clicked, this, [this] {
        const int row = m_planeList->currentRow();
        if (row < 0 || row >= int(m_planes.size()))
            return;
        m_planes.erase(m_planes.begin() + row);
        showPlanes();
        changed();
    });
    connect(m_planeList, &QListWidget::itemChanged, this, [this](QListWidgetItem* item) {
        const int row = m_planeList->row(item);
        if (row >= 0 && row < int(m_planes.size()))
            m_planes[size_t(row)].on = item->checkState() == Qt::Checked;
        changed();
    });
    connect(m_planeList, &QListWidget::currentRowChanged, this, &CutDock::showSelectedOffset);
    connect(m_offset, &QDoubleSpinBox::valueChanged, this, [this](double offset) {
        const int row = m_planeList->currentRow();
        if (row < 0 || row >= int(m_planes.size()))
            return;
        // Move the origin along the normal so that its distance from the centre is `offset`.
        CutPlane& p = m_planes[size_t(row)].plane;
        const Vec3 n = normalized(p.normal);
        const Vec3 centre = 0.5 * (m_bounds.lo + m_bounds.hi);
        p.origin = p.origin + (offset - dot(n, p.origin - centre)) * n;
        const QSignalBlocker block(m_planeList);
        m_planeList->item(row)->setText(planeText(p));
        changed();
    });
    return group;
}

void CutDock::setVolumeBounds(const CropBox& bounds) {
    m_bounds = bounds;
    if (!m_crop->isChecked())
        showBox(bounds);
    showSelectedOffset();
}

void CutDock::setCuts(const Cuts& cuts) {
    {
        const QSignalBlocker block(m_crop);
        m_crop->setChecked(cuts.crop.has_value());
    }
    showBox(cuts.crop.value_or(m_bounds));
    m_planes.clear();
    for (const CutPlane& p : cuts.clipPlanes)
        m_planes.push_back({p, true});
    showPlanes();
}

Cuts CutDock::cuts() const {
    Cuts c;
    if (m_crop->isChecked()) {
        CropBox box;
        for (int a = 0; a < 3; ++a) {
            box.lo[a] = m_lo[size_t(a)]->value();
            box.hi[a] = m_hi[size_t(a)]->value();
        }
        c.crop = box;
    }
    for (const Plane& p : m_planes)
        if (p.on)
            c.clipPlanes.push_back(p.plane);
    return c;
}

void CutDock::setCropBox(const CropBox& box) {
    {
        const QSignalBlocker block(m_crop);
        m_crop->setChecked(true);
    }
    showBox(box);
    changed();
}

void CutDock::setActiveCuts(const Cuts& cuts) {
    {
        const QSignalBlocker block(m_crop);
        m_crop->setChecked(cuts.crop.has_value());
    }
    if (cuts.crop)
        showBox(*cuts.crop);
    size_t next = 0;
    for (Plane& p : m_planes)
        if (p.on && next < cuts.clipPlanes.size())
            p.plane = cuts.clipPlanes[next++];
    showPlanes();
    changed();
}

bool CutDock::handlesShown() const {
    return m_handles->isChecked();
}

void CutDock::addClipPlane(const CutPlane& plane) {
    if (int(m_planes.size()) >= Cuts::MaxClipPlanes)
        return;
    m_planes.push_back({plane, true});
    showPlanes();
    m_planeList->setCurrentRow(int(m_planes.size()) - 1);
    changed();
}

QString CutDock::croppedSizeText() const {
    const Cuts c = cuts();
    if (!c.crop)
        return {};
    const Vec3 size = c.crop->hi - c.crop->lo;
    return tr("cropped to %1 × %2 × %3 mm").arg(mm(size.x), mm(size.y), mm(size.z));
}

void CutDock::showBox(const CropBox& box) {
    for (int a = 0; a < 3; ++a) {
        const QSignalBlocker lo(m_lo[size_t(a)]), hi(m_hi[size_t(a)]);
        m_lo[size_t(a)]->setValue(box.lo[a]);
        m_hi[size_t(a)]->setValue(box.hi[a]);
    }
    m_size->setText(croppedSizeText());
}

void CutDock::showPlanes() {
    const QSignalBlocker block(m_planeList);
    const int row = m_planeList->currentRow();
    m_planeList->clear();
    for (const Plane& p : m_planes) {
        auto* item = new QListWidgetItem(planeText(p.plane), m_planeList);
        item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
        item->setCheckState(p.on ? Qt::Checked : Qt::Unchecked);
    }
    m_planeList->setCurrentRow(std::min(row, int(m_planes.size()) - 1));
    m_add->setEnabled(int(m_planes.size()) < Cuts::MaxClipPlanes);
    showSelectedOffset();
}

void CutDock::showSelectedOffset() {
    const int row = m_planeList->currentRow();
    const bool selected = row >= 0 && row < int(m_planes.size());
    m_offset->setEnabled(selected);
    m_flip->setEnabled(selected);
    m_remove->setEnabled(selected);
    if (!selected)
        return;
    const CutPlane& p = m_planes[size_t(row)].plane;
    const QSignalBlocker block(m_offset);
    m_offset->setValue(dot(normalized(p.normal), p.origin - 0.5 * (m_bounds.lo + m_bounds.hi)));
}

void CutDock::changed() {
    m_size->setText(croppedSizeText());
    emit cutsChanged(cuts());
}

} // namespace fovea
