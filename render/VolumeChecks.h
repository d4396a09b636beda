#pragma once

#include "Volume.h"

#include <string>
#include <vector>

namespace fovea {

// Geometry and value-map rules every loaded volume passes, whatever the
// reader, before anything renders it. "Fixed" goes on with a warning,
// "refused" throws InputError naming the rule.
//
// clang-format off
//   what                 rule                                           outcome
//   -------------------  ---------------------------------------------  ---------------------------
//   dims                 each >= 1, voxel count fits 64 bits            refused (VoxelGrid)
//   spacing NaN/inf/0    finite and non-zero                            refused
//   spacing < 0          |s|, that axis's direction column negated      fixed, warning
//   |spacing|            MinSpacingMm (1e-6) .. MaxSpacingMm (1e6)      refused outside
//   direction            all nine entries finite                        refused
//   direction columns    |1 - |c|| and |ci . cj| <= 1e-3                re-orthonormalised silently
//                        beyond it (singular matrices included)         refused
//   origin               finite, |each coordinate| <= MaxCoordinateMm   refused
//   the box's 8 corners  |each coordinate| <= MaxCoordinateMm (1e7)     refused
//   value map            scale finite and != 0, offset finite, values   refused
//                        of stored -32768 and 32767 finite
// clang-format on
//
// ITK 5.2's itk::ImageFileReader (itkImageFileReader.hxx) makes the same
// negative-spacing fix (and records ITK_original_spacing/direction); its
// ImageBase then throws only for a spacing of exactly 0 or a direction whose
// determinant is exactly 0. NaN, inf, tiny or huge spacings and
// non-orthonormal directions pass there. The loaders here call ImageIO
// directly, so none of that runs: these checks replace it. A bad direction
// is refused rather than replaced by the identity (as some readers do),
// because a silently wrong orientation is a wrong picture, left and right
// swapped without a sign.

// Largest |coordinate| accepted in patient space (mm): 10 km; beyond it float kernels lose the
// volume.
inline constexpr double MaxCoordinateMm = 1e7;
// Voxel sizes outside 1 nm .. 1 km are not scans; they would also push
// index <-> world arithmetic far from the float kernels' precision.
inline constexpr double MinSpacingMm = 1e-6;
inline constexpr double MaxSpacingMm = 1e6;
// Direction columns within this of unit length and of orthogonality are
// rounding in the writer (text with 6 digits) and are re-orthonormalised.
inline constexpr double OrthonormalTolerance = 1e-3;

// Checks a loaded volume's geometry and value map, whatever the reader. Fixes what may be fixed
// (appending a warning) and throws InputError naming the rule otherwise.
void checkVolumeGeometry(Volume& volume, std::vector<std::string>& warnings);
// The same rules but the value map's, on a grid before its voxels exist, so
// that a loader refuses bad geometry before it allocates.
void checkGridGeometry(Dims dims, Vec3& spacing, Vec3 origin, Mat3& direction, std::vector<std::string>& warnings);

} // namespace fovea
