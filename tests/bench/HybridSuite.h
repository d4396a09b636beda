#pragma once

#include "BenchReport.h"
#include "CpuSuite.h"

#include <QStringList>

#include <vector>

namespace fovea::bench {

// Issue 6's suite, the paper's Figures 5 and 6: frame time against ROI area
// (0-100 % of the view, a centred rectangle of the view's aspect) for
// CPU-only, GPU-only and hybrid frames, camera-moved frames (context + the
// whole ROI) and ROI-only frames (the ROI moved, the context kept) apart,
// with VTK's two mappers as baselines, each with its PSNR against the
// full-resolution reference.
std::vector<BenchRow> runHybridSuite(const BenchOptions& options, const std::vector<double>& budgetsMiB,
                                     const std::vector<double>& roiFractions, QStringList& failures);

} // namespace fovea::bench
