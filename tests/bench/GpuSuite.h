#pragma once

#include "BenchReport.h"
#include "CpuSuite.h"

#include <QStringList>

#include <vector>

namespace fovea::bench {

// Issue 5's suite: Fovea's GL context pass against vtkGPUVolumeRayCastMapper
// on the same context volume (same texture size), same scene and window,
// interleaved frame for frame, each with its error against the
// full-resolution reference, for each VRAM budget (so the context's error
// against its downsampling factor comes out too).
std::vector<BenchRow> runGpuSuite(const BenchOptions& options, const std::vector<double>& budgetsMiB,
                                  QStringList& failures);

} // namespace fovea::bench
