#pragma once

#include "BenchReport.h"
#include "CpuSuite.h"

#include <QStringList>

#include <vector>

namespace fovea::bench {

// Issue 18's suite: building the context volume. Fovea's context pass from
// voxels in memory to its first frame (built and streamed to the texture),
// then each way of building the context volume alone, timed (median) and
// judged by the frame the CPU ray caster draws from it against the scene's
// reference: Fovea's streamed filter, and ITK's discrete Gaussian (Fovea's
// pipeline before), recursive Gaussian and bin shrink, each resampled.
std::vector<BenchRow> runContextSuite(const BenchOptions& options, double budgetMiB, QStringList& failures);

} // namespace fovea::bench
