#pragma once

#include "BenchReport.h"
#include "CpuSuite.h"

#include <QStringList>
#include <vector>

namespace fovea::bench {

// Issue 35's suite: ray-start jitter off and on, interleaved frame for
// frame, in the CPU pass (one ray and four rays per pixel) and the GL pass
// (the context volume at the budget), each frame's error against the
// scene's reference (which has no jitter: it is the integral the jitter
// approximates). Writes the steep scene's frames off and on to
// OUT/jitter-<scene>-<pass>-<off|on>.png to look at.
std::vector<BenchRow> runJitterSuite(const BenchOptions& options, double budgetMiB,
                                     const QString& outDir, QStringList& failures);

} // namespace fovea::bench
