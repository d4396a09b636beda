#pragma once

#include "BenchReport.h"
#include "CpuSuite.h"

#include <QStringList>

#include <vector>

namespace fovea::bench {

// Issue 14's suite: shading on against off, Fovea against VTK's mappers with
// SetShade(1) and the same terms, interleaved frame for frame: the CPU pass
// against vtkFixedPointVolumeRayCastMapper on the full volume, the GL pass
// against vtkGPUVolumeRayCastMapper on the same context volume, each frame's
// error against the shaded (or unshaded) reference, and the memory the
// gradients take.
std::vector<BenchRow> runShadingSuite(const BenchOptions& options, double budgetMiB, QStringList& failures);

} // namespace fovea::bench
