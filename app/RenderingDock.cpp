#include "RenderingDock.h"

#include "BlendCombo.h"
#include "GradientOpacityEditor.h"
#include "MemoryBudgetRow.h"
#include "ShadingGroup.h"
#include "WidgetNames.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QSignalBlocker>

namespace fovea {
namespace {

constexpr double DefaultVramBudgetMiB = 1024; // DESIGN.md: when the driver does not tell

} // namespace

RenderingDock::RenderingDock(QWidget* parent) : QDockWidget(tr("Rendering"), parent) {
    named(this, "renderingDock");
    auto* body = new QWidget(this);
    auto* form = new QFormLayout(body);
    m_mode = named(new QComboBox(body), "renderModeCombo");
    m_mode->addItem(tr("Hybrid"), int(RenderMode::Hybrid));
    m_mode->addItem(tr("CPU only"), int(RenderMode::Cpu));
    m_mode->addItem(tr("GPU only"), int(RenderMode::Gpu));
    // Pre-integrated: segments across which the TF changes are refined into
    // pre-integrated sub-segments at the field's values (docs/DESIGN.md), so
    // steep TFs are right at the normal step, for 1.5-2x post's time.
    m_classification = named(new QComboBox(body), "classificationCombo");
    m_classification->addItem(tr("Post-classified"), int(Classification::Post));
    m_classification->addItem(tr("Pre-integrated"), int(Classification::Preintegrated));
    m_blend = makeBlendCombo(body, "blendCombo");
    m_contextScale = named(new QLabel(body), "contextScaleLabel");
    m_contextScale->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_contextScale->setWordWrap(true);
    m_keepFullResolution = named(new QCheckBox(tr("Keep full-resolution pixels while the camera stands still"), body),
                                 "keepFullResolutionCheckBox");
    m_keepFullResolution->setChecked(true);
    m_refine = named(new QCheckBox(tr("Refine the whole view to full resolution while the camera stands still"), body),
                     "progressiveRefinementCheckBox");
    m_refine->setChecked(true);
    m_overlay = named(new QCheckBox(tr("Show which pixels are full resolution"), body),
                      "showFullResolutionOverlayCheckBox");
    m_jitter = named(new QCheckBox(tr("Jitter ray starts (fine noise instead of wood grain)"), body),
                     "rayJitterCheckBox");
    m_jitter->setChecked(Scene{}.rayJitter);
    m_jitter->setToolTip(tr("Each ray starts a fraction of a step nearer, different from pixel to pixel: "
                            "the banding of a steep transfer function at the normal step becomes fine noise"));
    form->addRow(tr("Mode"), m_mode);
    form->addRow(tr("Blend"), m_blend);
    form->addRow(tr("Classification"), m_classification);
    form->addRow(tr("Sample distance"), buildSampleDistanceRow(body));
    form->addRow(m_jitter);
    form->addRow(tr("VRAM budget"), buildVramBudgetRow(body));
    form->addRow(tr("Memory budget"), new MemoryBudgetRow(body));
    form->addRow(tr("Context"), m_contextScale);
    form->addRow(m_keepFullResolution);
    form->addRow(m_refine);
    form->addRow(m_overlay);
    m_shading = new ShadingGroup(body);
    form->addRow(m_shading);
    m_gradientOpacity = new GradientOpacityEditor(body);
    form->addRow(m_gradientOpacity);
    setWidget(body);
    clearContextInfo();
    setSampleDistance(std::nullopt);
    setVramBudgetMiB(std::nullopt);
    connectControls();
}

QWidget* RenderingDock::buildSampleDistanceRow(QWidget* parent) {
    auto* row = new QWidget(parent);
    auto* layout = new QHBoxLayout(row);
    layout->setContentsMargins(0, 0, 0, 0);
    m_sampleDistance = named(new QDoubleSpinBox(row), "sampleDistanceSpinBox");
    m_sampleDistance->setRange(0.05, 10);
    m_sampleDistance->setDecimals(3);
    m_sampleDistance->setSingleStep(0.05);
    m_sampleDistance->setSuffix(" mm");
    m_sampleDistanceAuto = named(new QCheckBox(tr("voxel diagonal"), row), "sampleDistanceAutoCheckBox");
    layout->addWidget(m_sampleDistance, 1);
    layout->addWidget(m_sampleDistanceAuto);
    return row;
}

QWidget* RenderingDock::buildVramBudgetRow(QWidget* parent) {
    auto* row = new QWidget(parent);
    auto* layout = new QHBoxLayout(row);
    layout->setContentsMargins(0, 0, 0, 0);
    m_vramBudget = named(new QDoubleSpinBox(row), "vramBudgetSpinBox");
    m_vramBudget->setRange(16, 65536);
    m_vramBudget->setDecimals(0);
    m_vramBudget->setSingleStep(64);
    m_vramBudget->setSuffix(" MiB");
    m_vramBudget->setValue(DefaultVramBudgetMiB);
    m_vramBudgetAuto = named(new QCheckBox(tr("from the driver"), row), "vramBudgetAutoCheckBox");
    layout->addWidget(m_vramBudget, 1);
    layout->addWidget(m_vramBudgetAuto);
    return row;
}

void RenderingDock::connectControls() {
    connect(m_mode, &QComboBox::currentIndexChanged, this, [this] {
        updateEnabled();
        emit modeChanged(mode());
    });
    // editingFinished would lose arrow-key steps; valueChanged fires per keystroke,
    // which is what the other docks do too (a new frame per change).
    connect(m_classification, &QComboBox::currentIndexChanged, this,
            [this] { emit classificationChanged(classification()); });
    connect(m_blend, &QComboBox::currentIndexChanged, this, [this] {
        updateEnabled();
        emit blendChanged(blend());
    });
    connect(m_sampleDistance, &QDoubleSpinBox::valueChanged, this,
            [this] { emit sampleDistanceChanged(sampleDistance()); });
    connect(m_sampleDistanceAuto, &QCheckBox::toggled, this, [this](bool useDiagonal) {
        setSampleDistance(useDiagonal ? std::nullopt : std::optional(m_sampleDistance->value()));
        emit sampleDistanceChanged(sampleDistance());
    });
    connect(m_vramBudget, &QDoubleSpinBox::valueChanged, this, [this] { emit vramBudgetChanged(vramBudgetMiB()); });
    connect(m_vramBudgetAuto, &QCheckBox::toggled, this, [this](bool fromDriver) {
        setVramBudgetMiB(fromDriver ? std::nullopt : std::optional(m_vramBudget->value()));
        emit vramBudgetChanged(vramBudgetMiB());
    });
    connect(m_keepFullResolution, &QCheckBox::toggled, this, &RenderingDock::keepFullResolutionChanged);
    connect(m_overlay, &QCheckBox::toggled, this, &RenderingDock::overlayChanged);
    connect(m_refine, &QCheckBox::toggled, this, &RenderingDock::progressiveRefinementChanged);
    connect(m_jitter, &QCheckBox::toggled, this, &RenderingDock::rayJitterChanged);
    connect(m_keepFullResolution, &QCheckBox::toggled, this, &RenderingDock::updateEnabled);
    connect(m_shading, &ShadingGroup::shadingChanged, this, [this] { emit shadingChanged(shading()); });
    connect(m_gradientOpacity, &GradientOpacityEditor::pointsChanged, this, [this] { emit shadingChanged(shading()); });
}

RenderMode RenderingDock::mode() const { return RenderMode(m_mode->currentData().toInt()); }

Classification RenderingDock::classification() const {
    return Classification(m_classification->currentData().toInt());
}

Blend RenderingDock::blend() const { return chosenBlend(*m_blend).value_or(Blend::Composite); }

void RenderingDock::setBlend(Blend blend) {
    showBlend(*m_blend, blend);
    updateEnabled();
}

void RenderingDock::setClassification(Classification c) {
    const QSignalBlocker blocker(m_classification);
    m_classification->setCurrentIndex(m_classification->findData(int(c)));
}

std::optional<double> RenderingDock::sampleDistance() const {
    if (m_sampleDistanceAuto->isChecked())
        return std::nullopt;
    return m_sampleDistance->value();
}

std::optional<double> RenderingDock::vramBudgetMiB() const {
    if (m_vramBudgetAuto->isChecked())
        return std::nullopt;
    return m_vramBudget->value();
}

bool RenderingDock::keepFullResolution() const { return m_keepFullResolution->isChecked(); }
bool RenderingDock::showFullResolutionOverlay() const { return m_overlay->isChecked(); }
bool RenderingDock::progressiveRefinement() const { return m_refine->isChecked(); }

bool RenderingDock::rayJitter() const { return m_jitter->isChecked(); }

void RenderingDock::setRayJitter(bool on) {
    const QSignalBlocker blocker(m_jitter);
    m_jitter->setChecked(on);
}
Shading RenderingDock::shading() const {
    Shading s = m_shading->shading();
    s.gradientOpacity = m_gradientOpacity->points();
    return s;
}

void RenderingDock::setMode(RenderMode mode) {
    const QSignalBlocker blocker(m_mode);
    m_mode->setCurrentIndex(m_mode->findData(int(mode)));
    updateEnabled();
}

void RenderingDock::setSampleDistance(std::optional<double> mm) {
    const QSignalBlocker a(m_sampleDistance), b(m_sampleDistanceAuto);
    m_sampleDistanceAuto->setChecked(!mm);
    m_sampleDistance->setValue(mm.value_or(m_voxelDiagonal));
    m_sampleDistance->setEnabled(mm.has_value());
}

void RenderingDock::setSampleDistanceRange(double lo, double hi) {
    const QSignalBlocker blocker(m_sampleDistance);
    // Three decimals shown: round the floor up, so the box never offers less.
    m_sampleDistance->setRange(std::ceil(lo * 1000.0) / 1000.0, hi);
}

void RenderingDock::setVoxelDiagonal(double mm) {
    m_voxelDiagonal = mm;
    m_sampleDistanceAuto->setToolTip(tr("The volume's voxel diagonal, %1 mm").arg(mm, 0, 'f', 3));
    if (!sampleDistance()) {
        const QSignalBlocker blocker(m_sampleDistance);
        m_sampleDistance->setValue(mm);
    }
}

void RenderingDock::setVramBudgetMiB(std::optional<double> mib) {
    const QSignalBlocker a(m_vramBudget), b(m_vramBudgetAuto);
    m_vramBudgetAuto->setChecked(!mib);
    if (mib)
        m_vramBudget->setValue(*mib);
    // With the driver's figure the box keeps the last value typed, ready for unticking.
    m_vramBudget->setEnabled(mib.has_value());
}

void RenderingDock::setKeepFullResolution(bool keep) {
    const QSignalBlocker blocker(m_keepFullResolution);
    m_keepFullResolution->setChecked(keep);
}

void RenderingDock::setProgressiveRefinement(bool on) {
    const QSignalBlocker blocker(m_refine);
    m_refine->setChecked(on);
}

void RenderingDock::setShowFullResolutionOverlay(bool show) {
    const QSignalBlocker blocker(m_overlay);
    m_overlay->setChecked(show);
}

void RenderingDock::setScene(const Scene& scene) {
    setMode(scene.mode);
    setClassification(scene.classification);
    setBlend(scene.blend);
    setSampleDistance(scene.sampleDistance);
    setRayJitter(scene.rayJitter);
    setVramBudgetMiB(scene.vramBudgetMiB);
    m_shading->setShading(scene.shading);
    m_gradientOpacity->setPoints(scene.shading.gradientOpacity);
}

void RenderingDock::setContextInfo(double scale, Dims dims, const QString& gpuName) {
    QString text = tr("scale %1 → %2×%3×%4").arg(scale, 0, 'f', 3).arg(dims.x).arg(dims.y).arg(dims.z);
    if (!gpuName.isEmpty())
        text += tr(" on %1").arg(gpuName);
    m_contextScale->setText(text);
}

void RenderingDock::clearContextInfo() { m_contextScale->setText(QStringLiteral("—")); }

// Full-resolution pixels and their overlay exist only where the CPU renders.
void RenderingDock::updateEnabled() {
    const bool cpuPixels = mode() != RenderMode::Gpu;
    m_keepFullResolution->setEnabled(mode() == RenderMode::Hybrid);
    // Refinement grows the kept pixels: without them there is nothing to grow.
    m_refine->setEnabled(mode() == RenderMode::Hybrid && m_keepFullResolution->isChecked());
    m_overlay->setEnabled(cpuPixels);
    m_vramBudget->parentWidget()->setEnabled(mode() != RenderMode::Cpu);
    // A projection classifies one value per ray: no segments, no shading.
    const bool composite = !isProjection(blend());
    m_classification->setEnabled(composite);
    m_shading->setEnabled(composite);
    m_gradientOpacity->setEnabled(composite);
}

} // namespace fovea
