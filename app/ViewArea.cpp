#include "ViewArea.h"

#include "VolumeView.h"
#include "WidgetNames.h"

#include <QGridLayout>

namespace fovea {

ViewArea::ViewArea(VolumeView* view, QWidget* parent)
    : QWidget(parent), m_grid(new QGridLayout(this)) {
    named(this, "viewArea");
    m_grid->setContentsMargins(0, 0, 0, 0);
    m_grid->setSpacing(2);
    m_grid->addWidget(view, 0, 0);
    const int cells[3][2] = {{0, 1}, {1, 0}, {1, 1}};
    for (SliceOrientation o : AllSliceOrientations) {
        auto* slice = new SliceView(o, this);
        m_slices[size_t(o)] = slice;
        m_grid->addWidget(slice, cells[int(o)][0], cells[int(o)][1]);
        connect(slice, &SliceView::crosshairMoved, this, &ViewArea::setCrosshair);
        connect(slice, &SliceView::clipHereRequested, this, &ViewArea::clipHereRequested);
        connect(slice, &SliceView::cropBoxDragged, this, &ViewArea::cropBoxDragged);
        connect(slice, &SliceView::tiltDragged, this, &ViewArea::setTilt);
        connect(slice, &SliceView::resetTiltRequested, this, &ViewArea::resetTilt);
        // The slices' window is theirs: a right drag in one sets all three, never the 3-D TF.
        connect(slice, &SliceView::windowDragged, this, [this](WindowLevel w) {
            for (SliceView* other : m_slices)
                other->setWindow(w);
        });
    }
    setSliceLayout(false);
}

void ViewArea::setSliceLayout(bool on) {
    m_sliceLayout = on;
    for (SliceView* slice : m_slices)
        slice->setVisible(on);
    // Stretch on an empty row or column would keep its share of the space.
    m_grid->setColumnStretch(0, 1);
    m_grid->setRowStretch(0, 1);
    m_grid->setColumnStretch(1, on ? 1 : 0);
    m_grid->setRowStretch(1, on ? 1 : 0);
}

void ViewArea::setVolume(std::shared_ptr<const Volume> volume) {
    m_tilt = {}; // a new volume opens on its acquisition axes
    for (SliceView* slice : m_slices)
        slice->setVolume(volume);
    if (volume) {
        const Dims d = volume->dims();
        setCrosshair(volume->indexToWorld(
            {0.5 * double(d.x - 1), 0.5 * double(d.y - 1), 0.5 * double(d.z - 1)}));
    }
}

void ViewArea::setWindow(WindowLevel window) {
    for (SliceView* slice : m_slices)
        slice->setWindow(window);
}

void ViewArea::setInterpolation(SliceInterpolation interpolation) {
    for (SliceView* slice : m_slices)
        slice->setInterpolation(interpolation);
}

void ViewArea::setCrosshair(Vec3 point) {
    m_crosshair = point;
    for (SliceView* slice : m_slices)
        slice->setCrosshair(point);
    emit crosshairChanged(point);
}

void ViewArea::setAnnotations(bool shown, double sliceThicknessMm) {
    for (SliceView* slice : m_slices) {
        slice->setAnnotationsShown(shown);
        slice->setSliceThickness(sliceThicknessMm);
    }
}

void ViewArea::setTilt(const Mat3& tilt) {
    m_tilt = tilt;
    for (SliceView* slice : m_slices)
        slice->setTilt(tilt);
}

void ViewArea::setCropBox(std::optional<CropBox> box) {
    for (SliceView* slice : m_slices)
        slice->setCropBox(box);
}

} // namespace fovea
