#include "VolumeFileReader.h"

#include <itkImageIOBase.h>
#include <itkImageIOFactory.h>
// Only the reader's header pulls in ITK's generated IO factory registration
// (ITK_USE_FILE); without it CreateImageIO finds no NRRD/Meta/NIfTI IO in a
// program that does not itself include an ITK reader.
#include <itkImageFileReader.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

namespace fovea {
namespace {

using IOComponent = itk::IOComponentEnum;

bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() &&
           std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                      [](char a, char b) { return std::tolower(a) == std::tolower(b); });
}

// Fills the volume from native values through the map that preserves their range.
template <typename T>
void mapInto(const std::vector<T>& native, Volume& volume, std::vector<std::string>& warnings) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    bool integral = true;
    for (T v : native) {
        const double d = double(v);
        if (!std::isfinite(d))
            throw InputError("the image holds NaN or infinite values");
        lo = std::min(lo, d);
        hi = std::max(hi, d);
        integral = integral && d == std::floor(d);
    }
    if (native.empty())
        return;
    ValueMap map;
    if (integral && lo >= -32768 && hi <= 32767) {
        map = {1.0, 0.0};
    } else if (integral && hi - lo <= 65535) {
        map = {1.0, lo + 32768.0}; // exact shift into int16
    } else {
        map = {(hi - lo) / 65535.0, lo + 32768.0 * (hi - lo) / 65535.0};
        if (map.scale == 0)
            map.scale = 1.0;
        warnings.push_back("values were quantised to 16 bits (step " + std::to_string(map.scale) + ")");
    }
    volume.valueMap = map;
    int16_t* out = volume.data();
    for (size_t i = 0; i < native.size(); ++i)
        out[i] = int16_t(std::clamp(std::lround(map.toStored(double(native[i]))), -32768L, 32767L));
}

template <typename T>
void readMapped(itk::ImageIOBase& io, Volume& volume, std::vector<std::string>& warnings) {
    std::vector<T> native;
    native.resize(size_t(volume.voxelCount()));
    io.Read(native.data());
    mapInto(native, volume, warnings);
}

} // namespace

bool isVolumeFileName(const std::string& path) {
    for (const char* ext : {".nrrd", ".nhdr", ".mha", ".mhd", ".nii", ".nii.gz"})
        if (endsWith(path, ext))
            return true;
    return false;
}

VolumeFile readVolumeFile(const std::string& path) {
    if (!std::filesystem::is_regular_file(path))
        throw InputError(path + ": no such file");
    auto io = itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::IOFileModeEnum::ReadMode);
    if (!io)
        throw InputError(path + ": not a NRRD, MetaImage or NIfTI file ITK can read");
    VolumeFile result;
    try {
        io->SetFileName(path);
        io->ReadImageInformation();
        const unsigned dimsCount = io->GetNumberOfDimensions();
        if (dimsCount < 2 || dimsCount > 3)
            throw InputError(path + ": " + std::to_string(dimsCount) + "-D images are not supported");
        if (io->GetNumberOfComponents() != 1)
            throw InputError(path + ": images with " + std::to_string(io->GetNumberOfComponents()) +
                             " components per voxel are not supported");
        Dims dims{int64_t(io->GetDimensions(0)), int64_t(io->GetDimensions(1)),
                  dimsCount == 3 ? int64_t(io->GetDimensions(2)) : 1};
        Volume volume(dims);
        Mat3 direction;
        for (unsigned axis = 0; axis < 3; ++axis) {
            const bool present = axis < dimsCount;
            volume.spacing[int(axis)] = present ? io->GetSpacing(axis) : 1.0;
            volume.origin[int(axis)] = present ? io->GetOrigin(axis) : 0.0;
            if (present) {
                const std::vector<double> column = io->GetDirection(axis);
                for (unsigned row = 0; row < 3; ++row)
                    direction.m[row][axis] = row < column.size() ? column[row] : (row == axis ? 1 : 0);
            }
        }
        volume.direction = direction;
        // ImageIO reads the region it is given; ITK's reader normally sets it.
        itk::ImageIORegion region(dimsCount);
        for (unsigned axis = 0; axis < dimsCount; ++axis) {
            region.SetIndex(axis, 0);
            region.SetSize(axis, io->GetDimensions(axis));
        }
        io->SetIORegion(region);
        switch (io->GetComponentType()) {
        case IOComponent::SHORT:
            io->Read(volume.data());
            break;
        case IOComponent::UCHAR: readMapped<uint8_t>(*io, volume, result.warnings); break;
        case IOComponent::CHAR: readMapped<int8_t>(*io, volume, result.warnings); break;
        case IOComponent::USHORT: readMapped<uint16_t>(*io, volume, result.warnings); break;
        case IOComponent::INT: readMapped<int32_t>(*io, volume, result.warnings); break;
        case IOComponent::UINT: readMapped<uint32_t>(*io, volume, result.warnings); break;
        case IOComponent::FLOAT: readMapped<float>(*io, volume, result.warnings); break;
        case IOComponent::DOUBLE: readMapped<double>(*io, volume, result.warnings); break;
        default:
            throw InputError(path + ": voxel type " +
                             itk::ImageIOBase::GetComponentTypeAsString(io->GetComponentType()) +
                             " is not supported");
        }
        result.volume = std::move(volume);
    } catch (const itk::ExceptionObject& e) {
        throw InputError(path + ": " + e.GetDescription());
    }
    return result;
}

} // namespace fovea
