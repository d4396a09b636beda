// A DICOMDIR beside two real image files: the record walk, its file-ID
// checks (no way out of the folder, names the file system refuses) and the
// scan of whatever the records name.
#include "DicomScan.h"
#include "DicomWriter.h"
#include "FuzzSupport.h"
#include "Phantom.h"

namespace {

const std::string& folderWithImages() {
    static const std::string folder = [] {
        const std::filesystem::path dir = fovea::fuzz::scratchFolder() / "dicomdir";
        std::filesystem::create_directories(dir);
        fovea::Volume v(fovea::Dims{4, 4, 2});
        for (int64_t i = 0; i < v.voxelCount(); ++i)
            v.data()[i] = int16_t(i);
        fovea::DicomWriteOptions options;
        options.fileNamePrefix = "IMG";
        fovea::writeDicomSeries(v, (dir / "IMAGES").string(), options);
        return dir.string();
    }();
    return folder;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace fovea;
    if (size > fuzz::MaxInputBytes)
        return 0;
    fuzz::limitLoaderMemory();
    const std::string dir = folderWithImages();
    const std::string path = fuzz::writeScratch("dicomdir/DICOMDIR", data, size);
    try {
        scanDicom(path);
    } catch (const InputError&) {
    }
    return 0;
}
