#pragma once

// What the suites share: the ROI shape of DESIGN.md's benchmark, the cached
// reference of a scene, and filling a row's timings and errors.

#include "BenchReport.h"
#include "CpuSuite.h"

#include <QStringList>
#include "ReferenceRenderer.h"
#include "Scene.h"

#include <QImage>
#include <QSize>

#include <cstdint>
#include <memory>
#include <vector>

namespace fovea::bench {

// A scene file of the suites, its name (the file's base name) and its volume,
// loaded with a line on stderr.
struct BenchScene {
    QString name;
    Scene scene;
    std::shared_ptr<const Volume> volume;
};
BenchScene loadBenchScene(const QString& file);

// A centred rectangle of the view's aspect covering `areaFraction` of it.
PixelRect centredRoi(int width, int height, double areaFraction);

// The full-resolution reference of DESIGN.md for this scene and view, from
// the cache when it is there (the suites share it by scene name and volume).
FloatImage sceneReference(const BenchOptions& options, const QString& sceneName, const Scene& scene,
                          const Volume& volume, const MinMaxBlocks& blocks, const Camera& camera,
                          const RayCastSettings& settings);

// An image's pixels as RGBA8 bytes, rows top first.
std::vector<uint8_t> bytesOf(const QImage& image);

// Median, min and max of the frame times.
void setTimes(BenchRow& row, const std::vector<double>& ms);
// PSNR and max error against the reference over the whole view, and PSNR
// over `roi` (NaN when it is empty).
void setErrors(BenchRow& row, const std::vector<uint8_t>& rgba, QSize size, const FloatImage& reference,
               PixelRect roi);
// A failure for every row without a frame time or an error figure.
void flagInvalidFrames(const QString& suite, const std::vector<BenchRow>& rows, QStringList& failures);

} // namespace fovea::bench
