#include "ResliceBaseline.h"

#include <vtkImageData.h>
#include <vtkImageReslice.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkShortArray.h>

namespace fovea::test {

struct ResliceBaseline::Pipeline {
    const Volume& volume;
    vtkNew<vtkImageData> image;
    vtkNew<vtkImageReslice> reslice;
    vtkNew<vtkMatrix4x4> axes;
};

ResliceBaseline::ResliceBaseline(const Volume& volume, int threads)
    : m_pipeline(new Pipeline{volume, {}, {}, {}}) {
    const Dims d = volume.dims();
    Pipeline& p = *m_pipeline;
    // VTK's image in the volume's own frame: ijk times the spacing, no direction.
    p.image->SetDimensions(int(d.x), int(d.y), int(d.z));
    p.image->SetSpacing(volume.spacing.x, volume.spacing.y, volume.spacing.z);
    p.image->SetOrigin(0, 0, 0);
    vtkNew<vtkShortArray> voxels;
    voxels->SetArray(const_cast<int16_t*>(volume.data()), volume.voxelCount(), 1);
    p.image->GetPointData()->SetScalars(voxels);
    p.reslice->SetInputData(p.image);
    p.reslice->SetOutputScalarType(VTK_FLOAT);
    p.reslice->SetOutputOrigin(0, 0, 0);
    if (threads > 0)
        p.reslice->SetNumberOfThreads(threads);
}

ResliceBaseline::~ResliceBaseline() = default;

void ResliceBaseline::render(const SlicePlane& plane, double depth, const SliceViewport& viewport,
                             WindowLevel window, SliceInterpolation interpolation, uint8_t* grey,
                             int64_t stride, int width, int height) {
    Pipeline& p = *m_pipeline;
    const Mat3 toLocal = p.volume.direction.transposed();
    const double half = 0.5 * viewport.mmPerPixel;
    const Vec3 first =
        toLocal * (planePoint(plane, {viewport.leftMm + half, viewport.topMm + half, depth}) -
                   p.volume.origin);
    const Vec3 columns[3] = {toLocal * plane.right, toLocal * plane.down, toLocal * plane.normal};
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
            p.axes->SetElement(r, c, columns[c][r]);
        p.axes->SetElement(r, 3, first[r]);
    }
    p.reslice->SetResliceAxes(p.axes);
    p.reslice->SetOutputSpacing(viewport.mmPerPixel, viewport.mmPerPixel, 1);
    p.reslice->SetOutputExtent(0, width - 1, 0, height - 1, 0, 0);
    if (interpolation == SliceInterpolation::Linear)
        p.reslice->SetInterpolationModeToLinear();
    else
        p.reslice->SetInterpolationModeToNearestNeighbor();
    // Outside: a stored value far past the window's dark end, black through the ramp.
    const GreyRamp ramp(p.volume.valueMap, window);
    p.reslice->SetBackgroundLevel(ramp.a >= 0 ? -1e7 : 1e7);
    p.reslice->Update();
    const float* values = static_cast<const float*>(p.reslice->GetOutput()->GetScalarPointer());
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            grey[int64_t(y) * stride + x] = ramp(values[int64_t(y) * width + x]);
}

} // namespace fovea::test
