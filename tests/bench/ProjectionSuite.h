#pragma once

#include "BenchReport.h"
#include "CpuSuite.h"

#include <QStringList>

#include <vector>

namespace fovea::bench {

// Issue 33's suite: MIP, MinIP and the mean, Fovea against VTK's mappers in
// the same blend mode, interleaved frame for frame, each with a W/L ramp and
// with the angio scene's TF: the CPU pass against
// vtkFixedPointVolumeRayCastMapper (which has no mean) on the full volume,
// the GL pass against vtkGPUVolumeRayCastMapper on the same context volume,
// every frame's error against Fovea's reference and against VTK's frame.
std::vector<BenchRow> runProjectionSuite(const BenchOptions& options, double budgetMiB, QStringList& failures);

} // namespace fovea::bench
