#pragma once

#include "Scene.h"
#include "Volume.h"

#include <QDockWidget>

#include <optional>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;

namespace fovea {

class GradientOpacityEditor;
class ShadingGroup;

// How frames are made: the render mode, the ray step, the GPU memory the
// context volume may take, and what happens to full-resolution pixels.
// Setters never emit; the signals report what the user changed.
class RenderingDock : public QDockWidget {
    Q_OBJECT
  public:
    explicit RenderingDock(QWidget* parent = nullptr);

    RenderMode mode() const;
    std::optional<double> sampleDistance() const; // none: the voxel diagonal
    std::optional<double> vramBudgetMiB() const;  // none: the driver's figure
    bool keepFullResolution() const;
    bool showFullResolutionOverlay() const;
    bool progressiveRefinement() const;
    bool rayJitter() const;

    Classification classification() const;
    Blend blend() const;
    void setMode(RenderMode mode);
    void setBlend(Blend blend);
    void setClassification(Classification c);
    void setSampleDistance(std::optional<double> mm);
    // What "voxel diagonal" means for the volume shown (the spin box shows it
    // while the default is in use).
    void setVoxelDiagonal(double mm);
    // The sample distances the volume allows (sampleDistanceRange): the spin
    // box offers no other, so a scene saved from the dock loads again.
    void setSampleDistanceRange(double lo, double hi);
    void setVramBudgetMiB(std::optional<double> mib);
    void setKeepFullResolution(bool keep);
    void setShowFullResolutionOverlay(bool show);
    void setProgressiveRefinement(bool on);
    void setRayJitter(bool on);
    Shading shading() const;
    // Mode, sample distance, jitter, budget and shading from a scene.
    void setScene(const Scene& scene);
    // The context volume the budget led to; clearContextInfo() when there is none.
    void setContextInfo(double scale, Dims dims, const QString& gpuName);
    void clearContextInfo();

  signals:
    void modeChanged(fovea::RenderMode mode);
    void classificationChanged(fovea::Classification classification);
    void blendChanged(fovea::Blend blend);
    void sampleDistanceChanged(std::optional<double> mm);
    void vramBudgetChanged(std::optional<double> mib);
    void keepFullResolutionChanged(bool keep);
    void overlayChanged(bool show);
    void progressiveRefinementChanged(bool on);
    void rayJitterChanged(bool on);
    void shadingChanged(const fovea::Shading& shading);

  private:
    QWidget* buildSampleDistanceRow(QWidget* parent);
    QWidget* buildVramBudgetRow(QWidget* parent);
    void connectControls();
    void updateEnabled();

    QComboBox* m_mode;
    QComboBox* m_classification;
    QComboBox* m_blend;
    QDoubleSpinBox* m_sampleDistance;
    QCheckBox* m_sampleDistanceAuto;
    QDoubleSpinBox* m_vramBudget;
    QCheckBox* m_vramBudgetAuto;
    QLabel* m_contextScale;
    QCheckBox* m_keepFullResolution;
    QCheckBox* m_overlay;
    QCheckBox* m_refine;
    QCheckBox* m_jitter;
    ShadingGroup* m_shading;
    GradientOpacityEditor* m_gradientOpacity;
    double m_voxelDiagonal = 1.0;
};

} // namespace fovea
