#pragma once

#include "BenchReport.h"

#include <QString>
#include <QSize>
#include <QStringList>

#include <vector>

namespace fovea::bench {

struct BenchOptions {
    QStringList scenes;          // scene files
    std::vector<QSize> sizes;    // window sizes
    int frames = 5;              // interleaved pairs per configuration
    int threads = 2;
    // The reference of test scenes, dt/8 and 16 rays per pixel, finer than
    // every setting the benchmark measures (DESIGN.md's dt/4 and 4 rays per
    // pixel for benchmark scenes cannot rank 16 rays or a step factor of 4).
    int referenceStepDivisor = 8;
    int referenceRays = 16;
    QString cacheDir;
    bool oversampling = true;
};

// Issue 4's suite: Fovea's CPU pass against vtkFixedPointVolumeRayCastMapper,
// interleaved frame for frame, each with its error against the reference;
// what empty-space skipping buys; ms against dB for oversampling settings.
std::vector<BenchRow> runCpuSuite(const BenchOptions& options, QStringList& failures);

} // namespace fovea::bench
