#pragma once

#include "Cuts.h"

#include <QDockWidget>

#include <array>
#include <vector>

class QCheckBox;
class QDoubleSpinBox;
class QGroupBox;
class QLabel;
class QListWidget;
class QPushButton;

namespace fovea {

// The crop box and the clip planes (DESIGN.md, "Cuts"): the box's six
// faces in patient mm with a Reset to the volume's box, and the clip
// planes, each on or off, flipped to keep its other side, or moved along
// its normal. Setters never emit; cutsChanged reports what the user changed.
class CutDock : public QDockWidget {
    Q_OBJECT
  public:
    explicit CutDock(QWidget* parent = nullptr);

    // The volume's box (patient mm): the faces' range and what Reset keeps.
    void setVolumeBounds(const CropBox& bounds);
    // Shows the cuts of a scene: its planes, all on.
    void setCuts(const Cuts& cuts);
    // The crop box when it is on, and the planes that are on.
    Cuts cuts() const;
    // Turns the crop on with this box (a slice view's outline dragged) and emits.
    void setCropBox(const CropBox& box);
    // The crop box and the planes that are on, in order, as the 3-D view's
    // handles dragged them (the planes that are off stay), and emits.
    void setActiveCuts(const Cuts& cuts);
    // Whether the 3-D view shows the cuts' handles (cutHandlesCheckBox).
    bool handlesShown() const;
    CropBox volumeBounds() const { return m_bounds; }
    // Adds a plane, on and selected, and emits.
    void addClipPlane(const CutPlane& plane);
    // The kept size of the box in mm, as the status line shows it
    // ("cropped to 120.0 × 80.0 × 200.0 mm"); empty without a crop.
    QString croppedSizeText() const;

  signals:
    void cutsChanged(const fovea::Cuts& cuts);
    // "Add plane" asks for a plane through the crosshair facing the camera.
    void addPlaneRequested();
    void handlesShownChanged(bool shown);

  private:
    QGroupBox* buildCropGroup();
    QGroupBox* buildPlaneGroup();
    void showBox(const CropBox& box);
    void showPlanes();
    void showSelectedOffset();
    void changed();

    CropBox m_bounds{{-100, -100, -100}, {100, 100, 100}};
    QGroupBox* m_crop = nullptr;
    std::array<QDoubleSpinBox*, 3> m_lo{}, m_hi{};
    QLabel* m_size = nullptr;
    QCheckBox* m_handles = nullptr;
    QListWidget* m_planeList = nullptr;
    QDoubleSpinBox* m_offset = nullptr;
    QPushButton *m_add = nullptr, *m_flip = nullptr, *m_remove = nullptr;
    struct Plane {
        CutPlane plane;
        bool on = true;
    };
    std::vector<Plane> m_planes;
};

} // namespace fovea
