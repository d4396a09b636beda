#pragma once

#include "BenchReport.h"

#include <QStringList>
#include <vector>

namespace fovea::bench {

// Issue 16's slice paging: a slice view of side x side pixels paged through
// every slice of `volumeSpec` (the vhf phantom's 1734 axial slices), each
// painted at once (QWidget::repaint: the slice drawn through the window and
// the overlays painted to the window), per orientation and interpolation;
// and the slice alone (renderSlice into a buffer). A frame rate is held when
// the 95th percentile frame is within 1 / fps. Issue 34's oblique rows page
// each view's plane tilted 30 degrees along its normal (300 planes), painted,
// resampled alone, and by VTK's vtkImageReslice on the same planes; they
// hold 60 fps nearest and 30 trilinear.
std::vector<BenchRow> runSliceSuite(const QString& volumeSpec, int side, double holdFps,
                                    QStringList& failures);

} // namespace fovea::bench
