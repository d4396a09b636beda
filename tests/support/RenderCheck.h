#pragma once

// What the CPU-pass suites share: a rendered RGBA8 image and the standard
// phantom views.

#include "CpuRayCaster.h"

#include <cmath>
#include <string>
#include <vector>

namespace fovea::test {

struct Image {
    int width = 0, height = 0;
    std::vector<uint8_t> rgba;
    uint8_t at(int x, int y, int c) const { return rgba[size_t((y * width + x) * 4 + c)]; }
};

// The whole w x h view through the CPU pass; pixels it does not write keep 7.
inline Image renderCpu(const Volume& volume, const TransferFunction& tf, const Camera& camera, int w, int h,
                       const RayCastSettings& settings, RayCastStats* stats = nullptr) {
    const MinMaxBlocks blocks(volume);
    const PreparedTransferFunction prepared(tf, volume, blocks);
    Image img{w, h, std::vector<uint8_t>(size_t(w * h * 4), 7)};
    const RayCastStats s = CpuRayCaster(volume, blocks)
                               .render(camera, w, h, {0, 0, w, h}, prepared, settings, img.rgba.data(), w * 4);
    if (stats)
        *stats = s;
    return img;
}

// The view from every kernel this CPU has, each asserted to be the one that
// ran: true when all give the scalar kernel's bytes. `why` names the first
// that differs (or did not run). A CPU with only the scalar kernel passes
// trivially: callers QSKIP first (skipUnlessSimd) where that would make the
// check empty.
inline bool everyKernelGivesTheSameBytes(const Volume& volume, const TransferFunction& tf, const Camera& camera,
                                         int w, int h, RayCastSettings settings, std::string* why = nullptr) {
    settings.kernel = MarchKernel::Scalar;
    RayCastStats stats;
    const Image scalar = renderCpu(volume, tf, camera, w, h, settings, &stats);
    for (MarchKernel k : kernelsOfThisCpu()) {
        settings.kernel = k;
        const Image image = renderCpu(volume, tf, camera, w, h, settings, &stats);
        if (stats.kernel != k || image.rgba != scalar.rgba) {
            if (why)
                *why = std::string(kernelName(k)) + (stats.kernel != k ? " did not run (" + std::string(kernelName(stats.kernel)) + " did)" : " gives other bytes than scalar");
            return false;
        }
    }
    return true;
}

// QSKIP unless this CPU has a kernel beside the scalar one.
#define FOVEA_SKIP_UNLESS_SIMD()                                                                                 \
    do {                                                                                                         \
        if (kernelsOfThisCpu().size() < 2)                                                                       \
            QSKIP("this CPU has only the scalar kernel: no other kernel to compare");                            \
    } while (false)

// VTK's reset camera for the volume's bounds, turned by azimuth and elevation.
inline Camera phantomCamera(const Volume& v, double az, double el, double aspect) {
    double b[6];
    v.bounds(b);
    Camera c = resetCamera(b, aspect);
    azimuth(c, az);
    elevation(c, el);
    orthogonalizeViewUp(c);
    return c;
}

// The rotation by `degrees` about `axis` (a direction matrix for tests).
inline Mat3 rotation(Vec3 axis, double degrees) { return rotationAbout(axis, degrees * M_PI / 180.0); }

// Deterministic noise in -500..1500 from `seed`, so that neighbouring
// voxels (and planes) differ.
inline Volume noisyVolume(Dims d, Vec3 spacing, uint32_t seed) {
    Volume v(d);
    uint32_t state = seed;
    for (int64_t i = 0; i < v.voxelCount(); ++i) {
        state = state * 1664525u + 1013904223u;
        v.data()[i] = int16_t(int(state >> 16) % 2000 - 500);
    }
    v.spacing = spacing;
    return v;
}

} // namespace fovea::test
