// BrickFile::open and read, the doors of the out-of-core cache, on
// arbitrary bytes: a file that is not a whole, undamaged brick file is
// refused with InputError; one that opens has a sane geometry and reads its
// first voxels (or names the brick that fails its checksum); a slab file
// maps as a volume only when every slab's checksum holds.
#include "BrickFile.h"
#include "FuzzRequire.h"
#include "FuzzSupport.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

using namespace fovea;
using fuzz::require;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size > fuzz::MaxInputBytes)
        return 0;
    const QString path = QString::fromStdString(fuzz::writeScratch("input.fvb", data, size));
    try {
        const auto file = BrickFile::open(path);
        const Dims d = file->geometry().dims;
        require(d.x >= 1 && d.y >= 1 && d.z >= 1);
        require(file->brickCount() >= 1);
        const IndexBox corner{{0, 0, 0},
                              {std::min<int64_t>(d.x, 40) - 1, std::min<int64_t>(d.y, 3) - 1, 0}};
        std::vector<int16_t> voxels(size_t(corner.voxelCount()));
        file->read(corner, voxels.data());
        if (file->isSlabFile()) { // the volume cache's shape: mapped, every slab checked
            const Volume volume = file->mapVolume();
            require(volume.dims() == d && volume.onDisk());
        }
    } catch (const InputError&) {
    }
    return 0;
}
