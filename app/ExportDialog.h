#pragma once

#include "SliceImage.h"

#include <QDialog>
#include <QSize>
#include <optional>

class QCheckBox;
class QComboBox;
class QLabel;
class QLineEdit;
class QSpinBox;

namespace fovea {

// A movie of the 3-D view: one turn about the view-up, or the keyframes
// added with File → Add Movie Keyframe.
enum class MovieKind { None, Orbit, Keyframes };

// What File → Export writes (DESIGN.md, "Export").
struct ExportRequest {
    std::optional<SliceOrientation> slice; // none: the 3-D view
    MovieKind movie = MovieKind::None;     // the 3-D view as a movie
    int frames = 36;                       // a movie's
    int fps = 25;
    // .png, .tif or .dcm (Secondary Capture); a movie: .mp4, .dcm (one
    // Multi-frame capture) or a folder (a series of single-frame captures)
    QString path;
    int scale = 1;                         // the 3-D view's pixels times this a side
    int raysPerPixel = 1;
    bool burnedInAnnotation = false; // the corners' patient and study text in the pixels
    QString sendTo; // a configured PACS node's name: a .dcm is sent there once written
};

// The export's choices: which view, the file (its suffix is the format),
// the 3-D view's scale and rays per pixel, and whether the corner text is
// burned in (off by default: a capture for the record says "NO").
class ExportDialog : public QDialog {
    Q_OBJECT
  public:
    // `viewSize`: the 3-D view's pixels; `slices`: whether the slice views
    // are shown; `keyframes`: the movie keyframes added (two make a movie).
    ExportDialog(QSize viewSize, bool slices, int keyframes = 0, QWidget* parent = nullptr);
    ExportRequest request() const;
    void setPath(const QString& path);

  private:
    void showSize();
    // A still's suffix for a still, a movie's for a movie.
    void matchSuffix();

    QSize m_viewSize;
    QComboBox* m_source;
    QLineEdit* m_path;
    QComboBox* m_scale;
    QComboBox* m_rays;
    QSpinBox* m_frames;
    QCheckBox* m_annotations;
    QComboBox* m_send;
    QLabel* m_size;
};

} // namespace fovea
