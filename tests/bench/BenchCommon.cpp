#include "BenchCommon.h"

#include "VolumeLoader.h"

#include <QFileInfo>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fovea::bench {

BenchScene loadBenchScene(const QString& file) {
    BenchScene s{QFileInfo(file).completeBaseName(), Scene::load(file), nullptr};
    std::fprintf(stderr, "scene %s: loading %s\n", qPrintable(s.name), qPrintable(s.scene.volume));
    s.volume = loadVolume(s.scene.volume).volume;
    return s;
}

PixelRect centredRoi(int w, int h, double areaFraction) {
    const double s = std::sqrt(areaFraction);
    const int rw = int(std::lround(w * s)), rh = int(std::lround(h * s));
    return {(w - rw) / 2, (h - rh) / 2, rw, rh};
}

FloatImage sceneReference(const BenchOptions& options, const QString& sceneName, const Scene& scene,
                          const Volume& volume, const MinMaxBlocks& blocks, const Camera& camera,
                          const RayCastSettings& settings) {
    ReferenceSettings r;
    r.stepDivisor = options.referenceStepDivisor;
    r.raysPerPixel = options.referenceRays;
    return cachedReference(options.cacheDir, (sceneName + ":" + scene.volume).toUtf8(), volume, blocks, camera,
                           scene.viewportWidth, scene.viewportHeight, scene.tf, settings, r);
}

std::vector<uint8_t> bytesOf(const QImage& image) {
    const QImage rgba = image.convertToFormat(QImage::Format_RGBA8888);
    return {rgba.constBits(), rgba.constBits() + rgba.sizeInBytes()};
}

void flagInvalidFrames(const QString& suite, const std::vector<BenchRow>& rows, QStringList& failures) {
    for (const BenchRow& r : rows)
        if (!(r.msMedian > 0) || !(r.psnrRef > 0))
            failures.append(QStringLiteral("%1 %2 %3 %4: no valid frame").arg(suite, r.scene, r.renderer, r.variant));
}

void setTimes(BenchRow& row, const std::vector<double>& ms) {
    row.frames = int(ms.size());
    row.msMedian = median(ms);
    row.msMin = ms.empty() ? 0 : *std::min_element(ms.begin(), ms.end());
    row.msMax = ms.empty() ? 0 : *std::max_element(ms.begin(), ms.end());
    if (!ms.empty()) {
        std::vector<double> sorted = ms;
        std::sort(sorted.begin(), sorted.end());
        row.msP95 = sorted[std::min(sorted.size() - 1, size_t(0.95 * double(sorted.size())))];
    }
}

void setErrors(BenchRow& row, const std::vector<uint8_t>& rgba, QSize size, const FloatImage& reference,
               PixelRect roi) {
    const int64_t stride = int64_t(size.width()) * 4;
    const ImageError whole = compareToReference(rgba.data(), stride, reference, {0, 0, size.width(), size.height()});
    row.psnrRef = whole.psnr;
    row.maxErrRef = whole.maxError;
    row.psnrRefRoi = roi.area() > 0 ? compareToReference(rgba.data(), stride, reference, roi).psnr : std::nan("");
}

} // namespace fovea::bench
