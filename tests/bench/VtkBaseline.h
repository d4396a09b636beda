#pragma once

#include "Blend.h"
#include "Camera.h"
#include "Cuts.h"
#include "Shading.h"
#include "TransferFunction.h"
#include "Volume.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace fovea::bench {

// VTK's own volume mappers on the same volume, camera, TF, sample distance
// and window: the baseline and the independent reference of the benchmark.
class VtkBaseline {
  public:
    enum class Mapper { FixedPoint, Gpu };

    VtkBaseline(const Volume& volume, Mapper mapper, int threads);
    ~VtkBaseline();
    VtkBaseline(const VtkBaseline&) = delete;
    VtkBaseline& operator=(const VtkBaseline&) = delete;

    void setScene(const Camera& camera, int width, int height, const TransferFunction& tf,
                  double sampleDistance, double opacityUnitDistance, Rgb background);
    // SetShade(1) and the same four terms, or ShadeOff().
    void setShading(const Shading& shading);
    // SetBlendModeTo... the same mode (VTK's fixed-point mapper has no mean).
    void setBlend(Blend blend);
    // The crop box as cropping region planes (SetCroppingRegionFlagsToSubVolume)
    // and the clip planes as AddClippingPlane, both in patient mm.
    void setCuts(const Cuts& cuts);
    // Renders one frame; returns its milliseconds. The pixels land in rgba()
    // (RGBA8, row 0 at the top like Fovea's).
    double render();
    const std::vector<uint8_t>& rgba() const { return m_rgba; }

  private:
    struct Pipeline;
    std::unique_ptr<Pipeline> m_p;
    std::vector<uint8_t> m_rgba;
    int m_width = 0, m_height = 0;
};

} // namespace fovea::bench
