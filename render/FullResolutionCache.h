#pragma once

#include "CpuRayCaster.h"

#include <QImage>

#include <cstdint>
#include <vector>

namespace fovea {

// The full-resolution pixels of the current view (DESIGN.md, "The hybrid
// frame"): what the CPU pass has rendered since the camera, viewport or TF
// last changed, so the sharp area grows as the ROI moves. Knows which pixels
// it holds; hands out the parts of a ROI still missing as rectangles.
class FullResolutionCache {
  public:
    // Empties the cache for a view of this size.
    void reset(int width, int height);
    int width() const { return m_width; }
    int height() const { return m_height; }

    // The parts of `roi` (clipped to the view) not yet held, as disjoint
    // rectangles: runs of rows whose missing spans are the same are merged,
    // so a ROI moved sideways costs one or two rectangles.
    std::vector<PixelRect> missing(PixelRect roi) const;
    // Copies `rect` from a view-sized RGBA8 buffer and marks it held.
    void store(const uint8_t* rgba, int64_t strideBytes, PixelRect rect);
    // Marks `rect` as not held (it is rendered again).
    void forget(PixelRect rect);
    bool holds(int x, int y) const { return m_held[size_t(y) * size_t(m_width) + size_t(x)] != 0; }
    int64_t heldPixels() const { return m_heldCount; }
    // 255 where a pixel is held, else 0 (Grayscale8, view-sized).
    QImage heldMask() const;

    // Writes the held pixels over `frame` (RGBA8888, view-sized), only inside
    // `clip` when given.
    void drawOver(QImage& frame, const PixelRect* clip = nullptr) const;

  private:
    int m_width = 0, m_height = 0;
    std::vector<uint8_t> m_rgba;
    std::vector<uint8_t> m_held;
    int64_t m_heldCount = 0;
};

// `rect` clipped to a width x height view (empty when outside).
PixelRect clipToView(PixelRect rect, int width, int height);

} // namespace fovea
