#pragma once

#include "BenchReport.h"
#include "CpuSuite.h"

#include <QStringList>

#include <vector>

namespace fovea::bench {

// Issue 7's localized oversampling: ms and PSNR against the reference for
// 1, 4, 16 and 64 rays per pixel in a centred 10 % ROI, against the same
// setting applied to the whole view (the angio scene by default).
std::vector<BenchRow> runOversamplingSuite(const BenchOptions& options, QStringList& failures);

} // namespace fovea::bench
