#include "VtkBaseline.h"

#include <vtkCamera.h>
#include <vtkColorTransferFunction.h>
#include <vtkFixedPointVolumeRayCastMapper.h>
#include <vtkGPUVolumeRayCastMapper.h>
#include <vtkImageData.h>
#include <vtkMatrix3x3.h>
#include <vtkNew.h>
#include <vtkPiecewiseFunction.h>
#include <vtkPlane.h>
#include <vtkPlaneCollection.h>
#include <vtkPointData.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkShortArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkVolume.h>
#include <vtkVolumeProperty.h>

#include <chrono>
#include <cstring>

namespace fovea::bench {

struct VtkBaseline::Pipeline {
    vtkNew<vtkImageData> image;
    vtkNew<vtkShortArray> scalars;
    vtkSmartPointer<vtkVolumeMapper> mapper;
    vtkNew<vtkPiecewiseFunction> opacity;
    vtkNew<vtkColorTransferFunction> color;
    vtkNew<vtkVolumeProperty> property;
    vtkNew<vtkVolume> actor;
    vtkNew<vtkRenderer> renderer;
    vtkNew<vtkRenderWindow> window;
    Mapper kind;
};

VtkBaseline::VtkBaseline(const Volume& volume, Mapper mapper, int threads)
    : m_p(std::make_unique<Pipeline>()) {
    Pipeline& p = *m_p;
    p.kind = mapper;
    const Dims d = volume.dims();
    p.image->SetDimensions(int(d.x), int(d.y), int(d.z));
    p.image->SetSpacing(volume.spacing.x, volume.spacing.y, volume.spacing.z);
    p.image->SetOrigin(volume.origin.x, volume.origin.y, volume.origin.z);
    double direction[9];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            direction[r * 3 + c] = volume.direction.m[r][c];
    p.image->SetDirectionMatrix(direction);
    // VTK reads Fovea's voxels in place (save = 1: VTK never frees them).
    p.scalars->SetArray(const_cast<int16_t*>(volume.data()), volume.voxelCount(), 1);
    p.image->GetPointData()->SetScalars(p.scalars);

    if (mapper == Mapper::FixedPoint) {
        vtkNew<vtkFixedPointVolumeRayCastMapper> m;
        m->SetNumberOfThreads(threads);
        m->SetImageSampleDistance(1.0);
        m->SetMinimumImageSampleDistance(1.0);
        m->SetMaximumImageSampleDistance(1.0);
        m->SetLockSampleDistanceToInputSpacing(0);
        p.mapper = m;
    } else {
        vtkNew<vtkGPUVolumeRayCastMapper> m;
        m->SetLockSampleDistanceToInputSpacing(0);
        p.mapper = m;
    }
    p.mapper->SetInputData(p.image);
    p.mapper->SetBlendModeToComposite();
    p.property->SetInterpolationTypeToLinear();
    p.property->ShadeOff();
    p.property->SetColor(p.color);
    p.property->SetScalarOpacity(p.opacity);
    p.actor->SetMapper(p.mapper);
    p.actor->SetProperty(p.property);
    p.renderer->AddVolume(p.actor);
    p.window->SetOffScreenRendering(1);
    p.window->AddRenderer(p.renderer);
    p.window->SetMultiSamples(0);
}

VtkBaseline::~VtkBaseline() = default;

void VtkBaseline::setScene(const Camera& camera, int width, int height, const TransferFunction& tf,
                           double sampleDistance, double opacityUnitDistance, Rgb background) {
    Pipeline& p = *m_p;
    m_width = width;
    m_height = height;
    p.window->SetSize(width, height);
    p.renderer->SetBackground(background.r, background.g, background.b);
    vtkCamera* c = p.renderer->GetActiveCamera();
    c->SetPosition(camera.position.x, camera.position.y, camera.position.z);
    c->SetFocalPoint(camera.focalPoint.x, camera.focalPoint.y, camera.focalPoint.z);
    c->SetViewUp(camera.viewUp.x, camera.viewUp.y, camera.viewUp.z);
    c->SetViewAngle(camera.viewAngle);
    c->SetParallelProjection(camera.parallel);
    c->SetParallelScale(camera.parallelScale);
    p.renderer->ResetCameraClippingRange();

    p.opacity->RemoveAllPoints();
    for (const auto& pt : tf.opacityPoints())
        p.opacity->AddPoint(pt.value, pt.opacity);
    p.color->RemoveAllPoints();
    for (const auto& pt : tf.colorPoints())
        p.color->AddRGBPoint(pt.value, pt.color.r, pt.color.g, pt.color.b);
    p.property->SetScalarOpacityUnitDistance(opacityUnitDistance);

    if (auto* fixed = vtkFixedPointVolumeRayCastMapper::SafeDownCast(p.mapper)) {
        fixed->SetAutoAdjustSampleDistances(0);
        fixed->SetSampleDistance(float(sampleDistance));
    }
    if (auto* gpu = vtkGPUVolumeRayCastMapper::SafeDownCast(p.mapper)) {
        gpu->SetAutoAdjustSampleDistances(0);
        gpu->SetSampleDistance(float(sampleDistance));
    }
}

void VtkBaseline::setShading(const Shading& shading) {
    vtkVolumeProperty& property = *m_p->property;
    property.SetShade(shading.enabled ? 1 : 0);
    property.SetAmbient(shading.ambient);
    property.SetDiffuse(shading.diffuse);
    property.SetSpecular(shading.specular);
    property.SetSpecularPower(shading.specularPower);
}

void VtkBaseline::setBlend(Blend blend) {
    vtkVolumeMapper& mapper = *m_p->mapper;
    switch (blend) {
    case Blend::Mip:
        return mapper.SetBlendModeToMaximumIntensity();
    case Blend::MinIp:
        return mapper.SetBlendModeToMinimumIntensity();
    case Blend::Average:
        return mapper.SetBlendModeToAverageIntensity();
    case Blend::Composite:
        return mapper.SetBlendModeToComposite();
    }
}

void VtkBaseline::setCuts(const Cuts& cuts) {
    vtkVolumeMapper& mapper = *m_p->mapper;
    mapper.SetCropping(cuts.crop.has_value());
    if (cuts.crop) {
        const CropBox& b = *cuts.crop;
        mapper.SetCroppingRegionPlanes(b.lo.x, b.hi.x, b.lo.y, b.hi.y, b.lo.z, b.hi.z);
        mapper.SetCroppingRegionFlagsToSubVolume();
    }
    mapper.RemoveAllClippingPlanes();
    for (const CutPlane& cut : cuts.clipPlanes) {
        vtkNew<vtkPlane> plane;
        plane->SetOrigin(cut.origin.x, cut.origin.y, cut.origin.z);
        plane->SetNormal(cut.normal.x, cut.normal.y, cut.normal.z);
        mapper.AddClippingPlane(plane);
    }
}

double VtkBaseline::render() {
    Pipeline& p = *m_p;
    const auto start = std::chrono::steady_clock::now();
    p.window->Render();
    p.window->WaitForCompletion(); // the GL work is done, not just queued
    const auto end = std::chrono::steady_clock::now();
    vtkNew<vtkUnsignedCharArray> pixels;
    p.window->GetRGBACharPixelData(0, 0, m_width - 1, m_height - 1, 0, pixels);
    // VTK's rows start at the bottom.
    m_rgba.resize(size_t(m_width) * size_t(m_height) * 4);
    const size_t row = size_t(m_width) * 4;
    for (int y = 0; y < m_height; ++y)
        std::memcpy(&m_rgba[size_t(y) * row], pixels->GetPointer(vtkIdType(size_t(m_height - 1 - y) * row)), row);
    for (size_t i = 3; i < m_rgba.size(); i += 4)
        m_rgba[i] = 255;
    return std::chrono::duration<double, std::milli>(end - start).count();
}

} // namespace fovea::bench
