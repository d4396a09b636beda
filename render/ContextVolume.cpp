#include "ContextVolume.h"

#include <itkCommand.h>
#include <itkDiscreteGaussianImageFilter.h>
#include <itkImportImageFilter.h>
#include <itkResampleImageFilter.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace fovea {
namespace {

using StoredImage = itk::Image<int16_t, 3>;
using RealImage = itk::Image<float, 3>;

// Fovea's voxels seen by ITK in place, without a copy.
StoredImage::Pointer wrap(const Volume& v) {
    auto importer = itk::ImportImageFilter<int16_t, 3>::New();
    itk::ImportImageFilter<int16_t, 3>::SizeType size;
    const Dims d = v.dims();
    size[0] = itk::SizeValueType(d.x);
    size[1] = itk::SizeValueType(d.y);
    size[2] = itk::SizeValueType(d.z);
    importer->SetRegion(itk::ImageRegion<3>(size));
    const double spacing[3] = {v.spacing.x, v.spacing.y, v.spacing.z};
    const double origin[3] = {v.origin.x, v.origin.y, v.origin.z};
    importer->SetSpacing(spacing);
    importer->SetOrigin(origin);
    StoredImage::DirectionType direction;
    for (unsigned r = 0; r < 3; ++r)
        for (unsigned c = 0; c < 3; ++c)
            direction(r, c) = v.direction.m[r][c];
    importer->SetDirection(direction);
    importer->SetImportPointer(const_cast<int16_t*>(v.data()), itk::SizeValueType(v.voxelCount()), false);
    importer->Update();
    return importer->GetOutput();
}

} // namespace

ContextScale contextScale(const Volume& volume, int64_t budgetBytes, int maxTexture3D) {
    if (maxTexture3D < 2)
        throw InputError("the GPU's 3-D texture limit (" + std::to_string(maxTexture3D) +
                         ") is too small for a context volume");
    const Dims n = volume.dims();
    const int64_t largest = std::max({n.x, n.y, n.z});
    const double ratio = double(budgetBytes) / double(volume.byteCount());
    ContextScale s;
    s.factor = std::min({1.0, std::cbrt(ratio), double(maxTexture3D) / double(largest)});
    // The relative nudge keeps cbrt's rounding (cbrt(1/8) = 0.4999...) from
    // losing a whole sample.
    auto along = [&](int64_t count) {
        if (s.factor >= 1.0 || count < 2)
            return count;
        const int64_t m = int64_t(std::floor(double(count) * s.factor * (1.0 + 1e-12)));
        return std::min(count, std::max<int64_t>(2, m));
    };
    auto fit = [&] {
        s.dims = {along(n.x), along(n.y), along(n.z)};
        s.bytes = s.dims.x * s.dims.y * s.dims.z * int64_t(sizeof(int16_t));
    };
    fit();
    // Axes held at 2 samples take more than their share: shrink the others
    // further until the budget holds, or nothing can shrink.
    for (int i = 0; i < 4096 && s.bytes > budgetBytes && s.factor > 0; ++i) {
        s.factor *= 0.99;
        fit();
    }
    for (int a = 0; a < 3; ++a)
        s.spacing[a] = s.dims[a] > 1 ? volume.spacing[a] * double(n[a] - 1) / double(s.dims[a] - 1)
                                     : volume.spacing[a];
    if (s.bytes > budgetBytes)
        throw InputError("a GPU budget of " + formatBytes(budgetBytes) + " cannot hold even a " +
                         std::to_string(s.dims.x) + "x" + std::to_string(s.dims.y) + "x" +
                         std::to_string(s.dims.z) + " context volume");
    return s;
}

Volume makeContextVolume(const Volume& volume, const ContextScale& scale, const std::atomic<bool>* cancel,
                         const std::function<void(double)>& progress) {
    Volume out(scale.dims);
    out.spacing = scale.spacing;
    out.origin = volume.origin;
    out.direction = volume.direction;
    out.valueMap = volume.valueMap;
    if (scale.dims == volume.dims()) {
        std::memcpy(out.data(), volume.data(), size_t(volume.byteCount()));
        return out;
    }

    const StoredImage::Pointer input = wrap(volume);
    auto smooth = itk::DiscreteGaussianImageFilter<StoredImage, RealImage>::New();
    smooth->SetInput(input);
    smooth->SetUseImageSpacingOn();
    itk::DiscreteGaussianImageFilter<StoredImage, RealImage>::ArrayType variance;
    for (unsigned a = 0; a < 3; ++a) {
        const bool shrinks = scale.dims[int(a)] < volume.dims()[int(a)];
        const double sigma = shrinks ? 0.5 * scale.spacing[int(a)] : 0.0;
        variance[a] = sigma * sigma;
    }
    smooth->SetVariance(variance);
    smooth->SetMaximumKernelWidth(64);
    smooth->SetMaximumError(0.01);

    auto resample = itk::ResampleImageFilter<RealImage, RealImage>::New();
    resample->SetInput(smooth->GetOutput());
    RealImage::SizeType size;
    size[0] = itk::SizeValueType(scale.dims.x);
    size[1] = itk::SizeValueType(scale.dims.y);
    size[2] = itk::SizeValueType(scale.dims.z);
    resample->SetSize(size);
    const double spacing[3] = {scale.spacing.x, scale.spacing.y, scale.spacing.z};
    resample->SetOutputSpacing(spacing);
    resample->SetOutputOrigin(input->GetOrigin());
    resample->SetOutputDirection(input->GetDirection());

    // Slab by slab along z: the smoothing reads only the input slab it needs
    // plus its kernel, and only one slab of float output exists at a time.
    auto observer = itk::CStyleCommand::New();
    observer->SetClientData(const_cast<std::atomic<bool>*>(cancel));
    observer->SetConstCallback([](const itk::Object* caller, const itk::EventObject&, void* data) {
        auto* flag = static_cast<const std::atomic<bool>*>(data);
        if (flag && flag->load())
            const_cast<itk::ProcessObject*>(static_cast<const itk::ProcessObject*>(caller))->AbortGenerateDataOn();
    });
    smooth->AddObserver(itk::ProgressEvent(), observer);
    const int64_t slabDepth = std::clamp<int64_t>(scale.dims.z / 16, 1, 64);
    const int64_t sliceVoxels = scale.dims.x * scale.dims.y;
    for (int64_t z0 = 0; z0 < scale.dims.z; z0 += slabDepth) {
        RealImage::RegionType slab;
        slab.SetIndex({0, 0, itk::IndexValueType(z0)});
        slab.SetSize({size[0], size[1], itk::SizeValueType(std::min(slabDepth, scale.dims.z - z0))});
        try {
            resample->GetOutput()->SetRequestedRegion(slab);
            resample->Update();
        } catch (const itk::ProcessAborted&) {
            return {};
        }
        if (cancel && cancel->load())
            return {};
        const RealImage* result = resample->GetOutput();
        const float* smoothed = result->GetBufferPointer() + result->ComputeOffset(slab.GetIndex());
        int16_t* voxels = out.data() + z0 * sliceVoxels;
        const int64_t count = int64_t(slab.GetNumberOfPixels());
        for (int64_t i = 0; i < count; ++i)
            voxels[i] = int16_t(std::clamp(std::floor(double(smoothed[i]) + 0.5), -32768.0, 32767.0));
        if (progress)
            progress(double(z0 + int64_t(slab.GetSize(2))) / double(scale.dims.z));
    }
    return out;
}

} // namespace fovea
