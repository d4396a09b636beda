#pragma once

#include "BenchReport.h"
#include "CpuSuite.h"

#include "CpuSceneRenderer.h"
#include "GlContext.h"
#include "MinMaxBlocks.h"
#include "ReferenceRenderer.h"
#include "Scene.h"

#include <QSize>
#include <QString>

#include <memory>
#include <vector>

namespace fovea::bench {

// One scene of a suite that sets Fovea beside VTK's mappers configured the
// same (blend mode, cuts, shading): the projection and cut suites.
struct SideBySideCase {
    QString suite;  // the CSV's suite column
    QString name;   // scene and variant: "paper ramp mip"; the variant is what follows the first word
    Scene scene;
    std::shared_ptr<const Volume> volume;
    const MinMaxBlocks* blocks = nullptr;
    const BenchOptions* options = nullptr;
    RayCastSettings settings() const;
    QSize size() const { return {scene.viewportWidth, scene.viewportHeight}; }
    Camera camera() const { return sceneCamera(scene, *volume); }
};

// The case's reference (cached), then runCpuSideBySide and runGpuSideBySide.
void runSideBySide(const SideBySideCase& c, const QString& sceneName, OffscreenGl& gl, double budgetMiB,
                   std::vector<BenchRow>& rows);
// The CPU pass against vtkFixedPointVolumeRayCastMapper on the full volume
// (none for a mean, which it lacks), interleaved frame for frame after a
// warm-up each; rows "fovea-cpu" and "vtk-fixed-point", errors against ref.
void runCpuSideBySide(const SideBySideCase& c, const QString& sceneName, const FloatImage& ref,
                      std::vector<BenchRow>& rows);
// The GL pass against vtkGPUVolumeRayCastMapper on the same context volume
// at this VRAM budget; rows "fovea-gpu" and "vtk-gpu".
void runGpuSideBySide(const SideBySideCase& c, const QString& sceneName, OffscreenGl& gl, double budgetMiB,
                      const FloatImage& ref, std::vector<BenchRow>& rows);

} // namespace fovea::bench
