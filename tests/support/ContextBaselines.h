#pragma once

#include "ContextVolume.h"

namespace fovea::bench {

// ITK's ways of building the context volume, for the context suite to set
// beside Fovea's own streamed filter (render/ContextFilter.h). Each smooths
// and resamples linearly onto the context grid of `scale`.

// The pipeline Fovea used before issue 18: itk::DiscreteGaussianImageFilter
// (variance (half the context spacing)^2 in mm^2, UseImageSpacing) into
// itk::ResampleImageFilter, streamed in z slabs of the output.
Volume itkDiscreteGaussianContext(const Volume& volume, const ContextScale& scale);
// itk::SmoothingRecursiveGaussianImageFilter (sigma half the context
// spacing, in mm) over the whole volume in float, then the resampling.
Volume itkRecursiveGaussianContext(const Volume& volume, const ContextScale& scale);
// itk::BinShrinkImageFilter by the whole factor nearest 1 / s per axis (a box
// average), then the resampling onto the context grid.
Volume itkBinShrinkContext(const Volume& volume, const ContextScale& scale);

} // namespace fovea::bench
