#pragma once

// What the CPU-pass suites share: a rendered RGBA8 image and the standard
// phantom views.

#include "CpuRayCaster.h"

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

} // namespace fovea::test
