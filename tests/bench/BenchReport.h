#pragma once

#include "Median.h"

#include <QString>
#include <QStringList>

#include <limits>
#include <vector>

namespace fovea::bench {

// One measured configuration: a row of the CSV.
struct BenchRow {
    QString suite, scene, renderer, variant;
    int width = 0, height = 0, raysPerPixel = 1, stepFactor = 1, threads = 0, frames = 0;
    double msMedian = 0, msMin = 0, msMax = 0;
    double msP95 = std::numeric_limits<double>::quiet_NaN(); // 95th percentile: what a frame rate "holds"
    double cpuMsMedian = 0; // process CPU time per frame: robust to other load
    double msamplesPerSecondPerCore = 0;
    double psnrRef = 0, psnrRefRoi = 0, maxErrRef = 0, psnrVsVtk = 0;
    // Against a reference traced along the same rays (same rays per pixel):
    // the error of the integration along each ray alone, which the step
    // factor controls, without the pixel's aliasing. NaN where not measured.
    double psnrRefSameRays = std::numeric_limits<double>::quiet_NaN();
    double budgetMiB = 0, contextScale = 1; // the GPU suite's context volume
    double roiFraction = 0;                 // the hybrid suite's ROI area / view area
};

bool writeCsv(const QString& path, const std::vector<BenchRow>& rows);
// Draws the folder's plots from its CSV files with tests/bench/plots.py
// (matplotlib); `only` names CSV files, empty for all. Returns why it could
// not, empty on success.
QString drawPlots(const QString& folder, const QStringList& only = {});

} // namespace fovea::bench
