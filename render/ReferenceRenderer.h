#pragma once

#include "Camera.h"
#include "CpuRayCaster.h"
#include "MinMaxBlocks.h"
#include "TransferFunction.h"
#include "Volume.h"

#include <QByteArray>
#include <QString>

#include <atomic>
#include <optional>
#include <vector>

namespace fovea {

// An image in linear 0..1 RGB floats, row 0 at the top.
struct FloatImage {
    int width = 0, height = 0;
    std::vector<float> rgb;
    float at(int x, int y, int c) const { return rgb[size_t((int64_t(y) * width + x) * 3 + c)]; }
};

struct ReferenceSettings {
    int stepDivisor = 8;  // dt / 8 on test scenes, dt / 4 on benchmark scenes
    int raysPerPixel = 16; // 16 on test scenes, 4 on benchmark scenes
    double transmittanceCutoff = 1e-6;
    int threads = 0;
};

// Ground truth for every error figure: the optical model of DESIGN.md in
// double precision, the TF evaluated exactly (no table), rays stopped only
// when transmittance falls below the cut-off. It shares no sampling code with
// the CPU ray caster, only the ray generation (Camera) and the min/max blocks,
// which it uses just to skip samples whose whole block the TF makes clear.
FloatImage renderReference(const Volume& volume, const MinMaxBlocks& blocks, const Camera& camera,
                           int width, int height, const TransferFunction& tf,
                           const RayCastSettings& settings, const ReferenceSettings& reference,
                           const std::atomic<bool>* cancel = nullptr);

// The reference's answer to CpuRayCaster::pick: the ray parameter (mm) of
// the first of its fine samples at which the ray's accumulated opacity
// reaches `opacity`, or none.
std::optional<double> referencePick(const Volume& volume, const MinMaxBlocks& blocks, const Camera& camera,
                                    int width, int height, double px, double py, const TransferFunction& tf,
                                    const RayCastSettings& settings, const ReferenceSettings& reference,
                                    double opacity = 0.5);

// Reference images cached on disk under `dir`, keyed by a hash of everything
// that determines them (`sceneKey` must name the volume and scene).
FloatImage cachedReference(const QString& dir, const QByteArray& sceneKey, const Volume& volume,
                           const MinMaxBlocks& blocks, const Camera& camera, int width, int height,
                           const TransferFunction& tf, const RayCastSettings& settings,
                           const ReferenceSettings& reference);

// Image error measures against a reference, on 0..255 values.
struct ImageError {
    double psnr = 0;  // dB, peak 255; infinite when equal
    double maxError = 0;
    double rmse = 0;
};
ImageError compareToReference(const uint8_t* rgba, int64_t strideBytes, const FloatImage& reference,
                              PixelRect region);
ImageError compareImages(const uint8_t* a, int64_t strideA, const uint8_t* b, int64_t strideB,
                         PixelRect region);

} // namespace fovea
