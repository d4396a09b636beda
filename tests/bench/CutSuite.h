#pragma once

#include "BenchReport.h"
#include "CpuSuite.h"

#include <QStringList>

#include <vector>

namespace fovea::bench {

// Issue 34's suite: the whole volume, a crop box, a clip plane and both,
// Fovea against VTK's mappers given the same cropping region planes and
// clipping plane, interleaved frame for frame: the CPU pass against
// vtkFixedPointVolumeRayCastMapper, the GL pass against
// vtkGPUVolumeRayCastMapper on the same context volume, every frame's error
// against Fovea's reference (which cuts its rays on its own) and VTK's frame.
std::vector<BenchRow> runCutSuite(const BenchOptions& options, double budgetMiB, QStringList& failures);

} // namespace fovea::bench
