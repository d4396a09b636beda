#include "VolumeFileReader.h"

#include "VolumeChecks.h"
#include "VolumeFileHeader.h"

#include <itkImageIOBase.h>
#include <itkImageIOFactory.h>
// Only the reader's header pulls in ITK's generated IO factory registration
// (ITK_USE_FILE); without it CreateImageIO finds no NRRD/Meta/NIfTI IO in a
// program that does not itself include an ITK reader.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <itkImageFileReader.h>
#include <limits>
#include <new>

namespace fovea {
namespace {

using IOComponent = itk::IOComponentEnum;

bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() &&
           std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                      [](char a, char b) { return std::tolower(a) == std::tolower(b); });
}

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

// ITK's descriptions span lines; InputError is one.
std::string oneLine(std::string s) {
    std::replace(s.begin(), s.end(), '\n', ' ');
    while (!s.empty() && s.back() == ' ')
        s.pop_back();
    return s;
}

// The map that keeps [lo, hi] in int16: exact when the values are integers
// that fit (shifted if need be), quantised otherwise. Never non-finite:
// hi - lo is computed once and refused when it overflows.
ValueMap rangeMap(double lo, double hi, bool integral, std::vector<std::string>& warnings) {
    if (integral && lo >= -32768 && hi <= 32767)
        return {1.0, 0.0};
    const double span = hi - lo;
    if (!std::isfinite(span))
        throw InputError("values span more than a double can represent (" + number(lo) + " .. " +
                         number(hi) + ")");
    if (integral && span <= 65535)
        return {1.0, lo + 32768.0}; // exact shift into int16
    ValueMap map{span / 65535.0, 0.0};
    if (map.scale == 0)
        map.scale = 1.0; // one value: any step maps it to -32768
    // 32768 * scale, not 32768 * span: the latter overflows near the double range.
    map.offset = lo + 32768.0 * map.scale;
    warnings.push_back("values were quantised to 16 bits (step " + std::to_string(map.scale) + ")");
    return map;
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
    const ValueMap map = rangeMap(lo, hi, integral, warnings);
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

// Bytes of the native buffer readMapped makes for one voxel; 0 for int16,
// which is read straight into the volume.
int64_t nativeBytes(IOComponent type, const std::string& path) {
    switch (type) {
    case IOComponent::SHORT:
        return 0;
    case IOComponent::UCHAR:
    case IOComponent::CHAR:
        return 1;
    case IOComponent::USHORT:
        return 2;
    case IOComponent::INT:
    case IOComponent::UINT:
    case IOComponent::FLOAT:
        return 4;
    case IOComponent::DOUBLE:
        return 8;
    default:
        throw InputError(path + ": voxel type " + itk::ImageIOBase::GetComponentTypeAsString(type) +
                         " is not supported");
    }
}

void readVoxels(itk::ImageIOBase& io, Volume& volume, std::vector<std::string>& warnings) {
    switch (io.GetComponentType()) {
    case IOComponent::SHORT:
        io.Read(volume.data());
        break;
    case IOComponent::UCHAR:
        readMapped<uint8_t>(io, volume, warnings);
        break;
    case IOComponent::CHAR:
        readMapped<int8_t>(io, volume, warnings);
        break;
    case IOComponent::USHORT:
        readMapped<uint16_t>(io, volume, warnings);
        break;
    case IOComponent::INT:
        readMapped<int32_t>(io, volume, warnings);
        break;
    case IOComponent::UINT:
        readMapped<uint32_t>(io, volume, warnings);
        break;
    case IOComponent::FLOAT:
        readMapped<float>(io, volume, warnings);
        break;
    case IOComponent::DOUBLE:
        readMapped<double>(io, volume, warnings);
        break;
    default:
        break; // refused by nativeBytes before anything was allocated
    }
}

Dims readDims(const itk::ImageIOBase& io, const std::string& path) {
    const unsigned dimsCount = io.GetNumberOfDimensions();
    if (dimsCount < 2 || dimsCount > 3)
        throw InputError(path + ": " + std::to_string(dimsCount) + "-D images are not supported");
    if (io.GetNumberOfComponents() != 1)
        throw InputError(path + ": images with " + std::to_string(io.GetNumberOfComponents()) +
                         " components per voxel are not supported");
    return {int64_t(io.GetDimensions(0)), int64_t(io.GetDimensions(1)),
            dimsCount == 3 ? int64_t(io.GetDimensions(2)) : 1};
}

VolumeGeometry readGeometry(const itk::ImageIOBase& io, Dims dims) {
    VolumeGeometry g;
    g.dims = dims;
    const unsigned dimsCount = io.GetNumberOfDimensions();
    for (unsigned axis = 0; axis < 3; ++axis) {
        const bool present = axis < dimsCount;
        g.spacing[int(axis)] = present ? io.GetSpacing(axis) : 1.0;
        g.origin[int(axis)] = present ? io.GetOrigin(axis) : 0.0;
        if (present) {
            const std::vector<double> column = io.GetDirection(axis);
            for (unsigned row = 0; row < 3; ++row)
                g.direction.m[row][axis] = row < column.size() ? column[row] : (row == axis ? 1 : 0);
        }
    }
    return g;
}

// Every buffer the load makes, checked before the first: the volume, the
// native copy readMapped reads into, and the copies the ImageIOs make
// themselves (NIfTI reads the whole image into its own buffer, MetaIO
// reads compressed data whole before inflating it).
void planMemory(const std::string& path, int64_t voxels, int64_t native, const DataLocation& where,
                int64_t diskBytesPerVoxel) {
    MemoryPlan plan(path);
    if (!voxelsGoToDisk(voxels)) // beyond the budget it goes to disk
        plan.add(voxels, int64_t(sizeof(int16_t)), "volume");
    plan.add(voxels, native, "native values");
    if (endsWith(path, ".nii") || endsWith(path, ".nii.gz"))
        plan.add(voxels, diskBytesPerVoxel, "NIfTI copy");
    else if (where.encoding == DataEncoding::Gzip &&
             (endsWith(path, ".mha") || endsWith(path, ".mhd")))
        plan.add(int64_t(std::filesystem::file_size(where.file)), 1, "compressed data");
    plan.check();
}

// readVolumeFile with everything ITK or the checks throw still raw.
VolumeFile readChecked(const std::string& path, const SliceProgress& progress) {
    // Before ITK opens anything: it would block on a FIFO named as data file.
    const DataLocation where = locateVolumeData(path);
    auto io = itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::IOFileModeEnum::ReadMode);
    if (!io)
        throw InputError(path + ": not a NRRD, MetaImage or NIfTI file ITK can read");
    io->SetFileName(path);
    io->ReadImageInformation();
    const Dims dims = readDims(*io, path);
    const VoxelGrid grid(dims);
    const int64_t native = nativeBytes(io->GetComponentType(), path);
    const int64_t diskBytes =
        where.bytesPerVoxel > 0 ? where.bytesPerVoxel : int64_t(io->GetComponentSize());
    checkDataSize(where, grid.voxelCount(), diskBytes);
    planMemory(path, grid.voxelCount(), native, where, diskBytes);

    VolumeFile result;
    // Beyond the memory budget the voxels live in the volume cache, keyed by
    // the header and data files as they are now.
    const bool cacheable = voxelsGoToDisk(grid.voxelCount());
    CachedVolume storage(cacheable ? "volume file " + fileIdentity(path) + fileIdentity(where.file.string()) : std::string(),
                         readGeometry(*io, dims), nullptr, progress);
    result.cache = storage.use();
    if (storage.reused()) {
        result.warnings = storage.notes();
        result.volume = storage.finish({});
        return result;
    }
    Volume& volume = storage.volume();
    // ImageIO reads the region it is given; ITK's reader normally sets it.
    itk::ImageIORegion region(io->GetNumberOfDimensions());
    for (unsigned axis = 0; axis < io->GetNumberOfDimensions(); ++axis) {
        region.SetIndex(axis, 0);
        region.SetSize(axis, io->GetDimensions(axis));
    }
    io->SetIORegion(region);
    try {
        readVoxels(*io, volume, result.warnings);
        checkVolumeGeometry(volume, result.warnings);
    } catch (const InputError& e) {
        throw InputError(path + ": " + e.what());
    }
    result.volume = storage.finish(result.warnings);
    // Why an earlier cache of the file was not used.
    result.warnings.insert(result.warnings.end(), storage.notes().begin(), storage.notes().end());
    return result;
}

} // namespace

bool isVolumeFileName(const std::string& path) {
    for (const char* ext : {".nrrd", ".nhdr", ".mha", ".mhd", ".nii", ".nii.gz"})
        if (endsWith(path, ext))
            return true;
    return false;
}

VolumeFile readVolumeFile(const std::string& path, const SliceProgress& progress) {
    if (!std::filesystem::is_regular_file(path))
        throw InputError(path + ": no such file");
    try {
        return readChecked(path, progress);
    } catch (const InputError&) {
        throw;
    } catch (const itk::ExceptionObject& e) {
        throw InputError(path + ": " + oneLine(e.GetDescription()));
    } catch (const std::bad_alloc&) {
        throw InputError(path + ": out of memory while reading");
    } catch (const std::exception& e) {
        // std::length_error and the like from ITK's buffers.
        throw InputError(path + ": " + oneLine(e.what()));
    }
}

} // namespace fovea
