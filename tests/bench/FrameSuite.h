#pragma once

#include "BenchReport.h"
#include "CpuSuite.h"

#include <QStringList>

#include <vector>

namespace fovea::bench {

// Issue 15's suite. (1) Serial against concurrent camera-moved hybrid
// frames over the ROI area (`fovea render`'s HeadlessRenderer, both on the
// same prepared scene, interleaved; the two frames must be identical).
// (2) The time until the whole view is full resolution with progressive
// refinement (RenderController on an offscreen context), with the refined
// fraction over time. (3) The longest gap between the events of a 5 ms
// timer during a rotate drag in the real MainWindow, serial against
// concurrent. Rows go to frame.csv; the curves to refinement.csv (drawn
// by plots.py); the gaps to drag-gaps.csv.
std::vector<BenchRow> runFrameSuite(const BenchOptions& options, double budgetMiB,
                                    const std::vector<double>& roiFractions, const QString& outDir,
                                    double dragSeconds, bool dragOnly, QStringList& failures);

} // namespace fovea::bench
