#include "ExportDialog.h"

#include "ExportFile.h"
#include "PacsSettings.h"
#include "WidgetNames.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>

namespace fovea {

namespace {

constexpr int StillData = -1, OrbitData = -2, KeyframesData = -3; // the view combo's non-slices

} // namespace

ExportDialog::ExportDialog(QSize viewSize, bool slices, int keyframes, QWidget* parent)
    : QDialog(parent), m_viewSize(viewSize) {
    named(this, "exportDialog");
    setWindowTitle(tr("Export"));
    auto* form = new QFormLayout(this);
    m_source = named(new QComboBox(this), "exportSourceCombo");
    m_source->addItem(tr("3-D view"), StillData);
    m_source->addItem(tr("3-D view: orbit movie"), OrbitData);
    if (keyframes >= 2)
        m_source->addItem(tr("3-D view: movie of the %1 keyframes").arg(keyframes), KeyframesData);
    if (slices)
        for (SliceOrientation o : AllSliceOrientations)
            m_source->addItem(tr("%1 slice view").arg(QString::fromLatin1(sliceOrientationName(o))),
                              int(o));
    m_path = named(new QLineEdit(QStringLiteral("fovea.png"), this), "exportPathEdit");
    m_path->setToolTip(
        tr(".png or .tif: an image; .dcm: a DICOM Secondary Capture in the open series' study; a "
           "movie: .mp4, .dcm (Multi-frame) or a folder (a series of captures)"));
    auto* browse = named(new QPushButton(tr("Browse…"), this), "exportBrowseButton");
    auto* pathRow = new QHBoxLayout;
    pathRow->addWidget(m_path, 1);
    pathRow->addWidget(browse);
    m_scale = named(new QComboBox(this), "exportScaleCombo");
    for (int s : {1, 2, 4})
        m_scale->addItem(tr("%1×").arg(s), s);
    m_rays = named(new QComboBox(this), "exportRaysCombo");
    for (int r : {1, 4, 16})
        m_rays->addItem(tr("%n ray(s) per pixel", "", r), r);
    m_frames = named(new QSpinBox(this), "exportFramesSpin");
    m_frames->setRange(2, 3600);
    m_frames->setValue(36);
    m_frames->setSuffix(tr(" frames"));
    m_frames->setToolTip(tr("A movie's frames, at 25 a second"));
    m_annotations =
        named(new QCheckBox(tr("Burn the patient and study text into the picture"), this),
              "exportAnnotationsCheckBox");
    m_send = named(new QComboBox(this), "exportSendCombo");
    m_send->addItem(tr("Keep it on this computer"), QString());
    for (const NamedPacsNode& n : loadPacsPreferences().nodes)
        m_send->addItem(tr("Also send it to %1").arg(n.name), n.name);
    m_send->setToolTip(
        tr("A DICOM Secondary Capture can be sent to a PACS node of the PACS settings (C-STORE)"));
    m_size = named(new QLabel(this), "exportSizeLabel");
    auto* buttons =
        named(new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this),
              "exportButtons");
    buttons->button(QDialogButtonBox::Ok)->setText(tr("Export"));
    form->addRow(tr("View"), m_source);
    form->addRow(tr("File"), pathRow);
    form->addRow(tr("Scale"), m_scale);
    form->addRow(tr("Quality"), m_rays);
    form->addRow(tr("Movie"), m_frames);
    form->addRow(tr("Size"), m_size);
    form->addRow(m_annotations);
    form->addRow(tr("PACS"), m_send);
    form->addRow(buttons);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    connect(browse, &QPushButton::clicked, this, [this] {
        const QString path = QFileDialog::getSaveFileName(
            this, tr("Export"), m_path->text(),
            tr("PNG (*.png);;TIFF (*.tif);;DICOM Secondary Capture (*.dcm);;MP4 movie (*.mp4)"));
        if (!path.isEmpty())
            m_path->setText(path);
    });
    connect(m_source, &QComboBox::currentIndexChanged, this, &ExportDialog::matchSuffix);
    connect(m_source, &QComboBox::currentIndexChanged, this, &ExportDialog::showSize);
    connect(m_scale, &QComboBox::currentIndexChanged, this, &ExportDialog::showSize);
    connect(m_path, &QLineEdit::textChanged, this, &ExportDialog::showSize);
    showSize();
}

void ExportDialog::matchSuffix() {
    const bool movie = m_source->currentData().toInt() <= OrbitData;
    QString path = m_path->text().trimmed();
    const QString suffix = QFileInfo(path).suffix().toLower();
    const bool still = suffix == "png" || suffix == "tif" || suffix == "tiff";
    if (movie && still)
        path = path.left(path.size() - suffix.size()) + QStringLiteral("mp4");
    else if (!movie && suffix == "mp4")
        path = path.left(path.size() - suffix.size()) + QStringLiteral("png");
    m_path->setText(path);
}

void ExportDialog::showSize() {
    const bool volume = m_source->currentData().toInt() < 0;
    const bool movie = m_source->currentData().toInt() <= OrbitData;
    m_frames->setEnabled(movie);
    const QString path = m_path->text().trimmed();
    m_send->setEnabled(isDicomPath(path) || (movie && isFolderPath(path)));
    m_rays->setEnabled(volume);
    const int s = m_scale->currentData().toInt();
    m_size->setText(volume ? tr("%1 × %2 pixels, rendered on the CPU at full resolution")
                                 .arg(m_viewSize.width() * s)
                                 .arg(m_viewSize.height() * s)
                           : tr("the slice view as shown, at %1× its pixels (resliced from the volume)").arg(s));
}

void ExportDialog::setPath(const QString& path) {
    m_path->setText(path);
}

ExportRequest ExportDialog::request() const {
    ExportRequest r;
    if (const int o = m_source->currentData().toInt(); o >= 0)
        r.slice = SliceOrientation(o);
    else if (o == OrbitData)
        r.movie = MovieKind::Orbit;
    else if (o == KeyframesData)
        r.movie = MovieKind::Keyframes;
    r.frames = m_frames->value();
    r.path = m_path->text().trimmed();
    r.scale = m_scale->currentData().toInt();
    r.raysPerPixel = m_rays->currentData().toInt();
    r.burnedInAnnotation = m_annotations->isChecked();
    if (m_send->isEnabled())
        r.sendTo = m_send->currentData().toString();
    return r;
}

} // namespace fovea
