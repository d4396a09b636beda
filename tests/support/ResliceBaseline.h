#pragma once

// VTK's vtkImageReslice on a slice view's plane: the baseline oblique MPR is
// held to (tst_obliqueslice) and timed against (the bench's slices suite).

#include "ObliqueSlice.h"

#include <memory>

namespace fovea::test {

class ResliceBaseline {
  public:
    // Wraps the volume's voxels without a copy; the volume must outlive it.
    // threads: VTK's own count (0: its default, one per core).
    explicit ResliceBaseline(const Volume& volume, int threads = 0);
    ~ResliceBaseline();
    ResliceBaseline(const ResliceBaseline&) = delete;
    ResliceBaseline& operator=(const ResliceBaseline&) = delete;

    // The plane at `depth`, on the viewport's pixel grid, resampled by VTK
    // (its default half-voxel border, as Fovea's inside) and put through the
    // same window; black outside the volume.
    void render(const SlicePlane& plane, double depth, const SliceViewport& viewport,
                WindowLevel window, SliceInterpolation interpolation, uint8_t* grey, int64_t stride,
                int width, int height);

  private:
    struct Pipeline;
    std::unique_ptr<Pipeline> m_pipeline;
};

} // namespace fovea::test
