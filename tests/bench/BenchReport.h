#pragma once

#include "Median.h"

#include <QString>
#include <QStringList>

#include <limits>
#include <utility>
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
// Bar chart of median ms per renderer and variant, grouped by scene and
// window size, each bar labelled with its PSNR against the reference.
bool writeTimingPlot(const QString& path, const QString& title, const std::vector<BenchRow>& rows);
// Frame time against ROI area, one line per renderer and variant, for one
// scene, window and budget (the paper's Figures 5 and 6).
bool writeRoiSweepPlot(const QString& path, const QString& title, const std::vector<BenchRow>& rows);
// Context error against its downsampling factor, one line per scene and size.
bool writeScalePlot(const QString& path, const QString& title, const std::vector<BenchRow>& rows);
// ms (log axis) against dB, one point per oversampling setting, joined along
// the step factors of each rays-per-pixel setting, or else along rays per pixel.
bool writeQualityPlot(const QString& path, const QString& title, const std::vector<BenchRow>& rows);

// Named curves of (x, y) with y a fraction from 0 to 1 (the refined part of
// the view against ms).
bool writeCurvePlot(const QString& path, const QString& title, const QString& xLabel, const QString& yLabel,
                    const std::vector<std::pair<QString, std::vector<std::pair<double, double>>>>& curves);

// Named polylines of (x, y), both axes linear from 0 to their largest value.
bool writeLinePlot(const QString& path, const QString& title, const QString& xLabel, const QString& yLabel,
                   const std::vector<std::pair<QString, std::vector<std::pair<double, double>>>>& curves);

} // namespace fovea::bench
