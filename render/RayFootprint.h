#pragma once

// Which voxels the CPU pass may read for a rectangle of a view: the box
// around every ray through the rectangle inside the volume, widened by what
// the trilinear read and the gradient reach. An out-of-core volume brings
// exactly this box into memory for an ROI (DESIGN.md "Volumes larger than
// memory").

#include "Camera.h"
#include "CpuRayCaster.h"
#include "VoxelWindow.h"

namespace fovea {

// Voxels beyond a sample's cell that a march reads: the cell's far corner
// (+1), the gradient's neighbours (-1, +2), and one more for the float
// rounding of sample positions.
inline constexpr int FootprintApron = 3;

// The index box, clamped to the volume, that holds every voxel the CPU pass
// reads for `pixels` of a width x height view of a volume with `geometry`
// (any rays per pixel, step, TF or shading). Empty when no ray through the
// rectangle meets the volume.
IndexBox rayFootprint(const Camera& camera, int width, int height, PixelRect pixels,
                      const VolumeGeometry& geometry);

} // namespace fovea
