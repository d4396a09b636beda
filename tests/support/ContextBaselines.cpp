#include "ContextBaselines.h"

#include <itkBinShrinkImageFilter.h>
#include <itkDiscreteGaussianImageFilter.h>
#include <itkImportImageFilter.h>
#include <itkNearestNeighborExtrapolateImageFunction.h>
#include <itkResampleImageFilter.h>
#include <itkSmoothingRecursiveGaussianImageFilter.h>

#include <algorithm>
#include <cmath>

namespace fovea::bench {
namespace {

using StoredImage = itk::Image<int16_t, 3>;
using RealImage = itk::Image<float, 3>;

// Fovea's voxels seen by ITK in place, without a copy.
StoredImage::Pointer wrap(const Volume& v) {
    auto importer = itk::ImportImageFilter<int16_t, 3>::New();
    itk::ImportImageFilter<int16_t, 3>::SizeType size;
    for (int a = 0; a < 3; ++a)
        size[unsigned(a)] = itk::SizeValueType(v.dims()[a]);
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

Volume emptyContext(const Volume& volume, const ContextScale& scale) {
    Volume out(scale.dims);
    out.spacing = scale.spacing;
    out.origin = volume.origin;
    out.direction = volume.direction;
    out.valueMap = volume.valueMap;
    return out;
}

template <class Image>
itk::SmartPointer<itk::ResampleImageFilter<Image, RealImage>> resampler(const Image* input, const ContextScale& scale,
                                                                        const StoredImage* grid) {
    auto resample = itk::ResampleImageFilter<Image, RealImage>::New();
    resample->SetInput(input);
    RealImage::SizeType size;
    for (int a = 0; a < 3; ++a)
        size[unsigned(a)] = itk::SizeValueType(scale.dims[a]);
    resample->SetSize(size);
    const double spacing[3] = {scale.spacing.x, scale.spacing.y, scale.spacing.z};
    resample->SetOutputSpacing(spacing);
    resample->SetOutputOrigin(grid->GetOrigin());
    resample->SetOutputDirection(grid->GetDirection());
    resample->SetExtrapolator(itk::NearestNeighborExtrapolateImageFunction<Image, double>::New());
    return resample;
}

void store(const float* smoothed, int64_t count, int16_t* voxels) {
    for (int64_t i = 0; i < count; ++i)
        voxels[i] = int16_t(std::clamp(std::floor(double(smoothed[i]) + 0.5), -32768.0, 32767.0));
}

template <class Filter>
Volume resampleWhole(const Volume& volume, const ContextScale& scale, Filter* smooth, const StoredImage* grid) {
    auto resample = resampler(smooth->GetOutput(), scale, grid);
    resample->Update();
    Volume out = emptyContext(volume, scale);
    store(resample->GetOutput()->GetBufferPointer(), out.voxelCount(), out.data());
    return out;
}

} // namespace

Volume itkDiscreteGaussianContext(const Volume& volume, const ContextScale& scale) {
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
    auto resample = resampler(smooth->GetOutput(), scale, input.GetPointer());
    Volume out = emptyContext(volume, scale);
    const int64_t slabDepth = std::clamp<int64_t>(scale.dims.z / 16, 1, 64);
    const int64_t sliceVoxels = scale.dims.x * scale.dims.y;
    for (int64_t z0 = 0; z0 < scale.dims.z; z0 += slabDepth) {
        RealImage::RegionType slab;
        slab.SetIndex({0, 0, itk::IndexValueType(z0)});
        slab.SetSize({itk::SizeValueType(scale.dims.x), itk::SizeValueType(scale.dims.y),
                      itk::SizeValueType(std::min(slabDepth, scale.dims.z - z0))});
        resample->GetOutput()->SetRequestedRegion(slab);
        resample->Update();
        const RealImage* result = resample->GetOutput();
        store(result->GetBufferPointer() + result->ComputeOffset(slab.GetIndex()), int64_t(slab.GetNumberOfPixels()),
              out.data() + z0 * sliceVoxels);
    }
    return out;
}

Volume itkRecursiveGaussianContext(const Volume& volume, const ContextScale& scale) {
    const StoredImage::Pointer input = wrap(volume);
    auto smooth = itk::SmoothingRecursiveGaussianImageFilter<StoredImage, RealImage>::New();
    smooth->SetInput(input);
    itk::SmoothingRecursiveGaussianImageFilter<StoredImage, RealImage>::SigmaArrayType sigma;
    for (unsigned a = 0; a < 3; ++a)
        sigma[a] = 0.5 * scale.spacing[int(a)];
    smooth->SetSigmaArray(sigma);
    return resampleWhole(volume, scale, smooth.GetPointer(), input.GetPointer());
}

Volume itkBinShrinkContext(const Volume& volume, const ContextScale& scale) {
    const StoredImage::Pointer input = wrap(volume);
    auto shrink = itk::BinShrinkImageFilter<StoredImage, StoredImage>::New();
    shrink->SetInput(input);
    for (unsigned a = 0; a < 3; ++a) {
        const double ratio = double(volume.dims()[int(a)]) / double(scale.dims[int(a)]);
        shrink->SetShrinkFactor(a, unsigned(std::max(1.0, std::round(ratio))));
    }
    return resampleWhole(volume, scale, shrink.GetPointer(), input.GetPointer());
}

} // namespace fovea::bench
