#pragma once

#include "BenchReport.h"
#include "CpuSuite.h"

#include <QStringList>

#include <vector>

namespace fovea::bench {

// Issue 19's suite: pre-integrated against post-classification, interleaved
// frame for frame, each frame's error against the reference (which is
// post-classified at dt/8 and 16 rays, the ground truth for both): the CPU
// pass at step factors 1, 2, 4 and 1 or 4 rays per pixel, VTK's fixed-point
// mapper beside it at step 1, the GL pass on the context volume, and the
// table's size against its error and build time.
std::vector<BenchRow> runClassificationSuite(const BenchOptions& options, double budgetMiB, QStringList& failures);

} // namespace fovea::bench
