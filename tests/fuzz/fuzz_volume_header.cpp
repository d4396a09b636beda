// Fuzzes the NRRD / MetaImage / NIfTI loader: the first byte picks the file
// name's extension, the rest is the file. InputError is the expected answer
// to bad input; any other exception, a crash or a sanitizer report is a
// finding. The memory cap makes big declared volumes a refusal rather than
// an allocation, so the fuzzer measures parsing, not the allocator.
#include "FuzzSupport.h"
#include "VolumeFileReader.h"

#include <array>
#include <cstdio>
#include <itkObject.h>

namespace {

constexpr std::array<const char*, 5> Extensions = {".mha", ".mhd", ".nrrd", ".nhdr", ".nii"};

void initialiseOnce() {
    static const bool done = [] {
        fovea::fuzz::limitLoaderMemory();
        itk::Object::GlobalWarningDisplayOff(); // ITK's warnings would drown the fuzzer's output
        return true;
    }();
    (void)done;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    initialiseOnce();
    if (size < 1 || size > fovea::fuzz::MaxInputBytes)
        return 0;
    const std::string file =
        fovea::fuzz::writeScratch(std::string("input") + Extensions[data[0] % Extensions.size()], data + 1, size - 1);
    // FUZZ_VOLUME_VERBOSE=1 says what each input got, to check a seed does what it is meant to.
    static const bool verbose = std::getenv("FUZZ_VOLUME_VERBOSE") != nullptr;
    try {
        const fovea::VolumeFile read = fovea::readVolumeFile(file);
        if (verbose)
            std::fprintf(stderr, "read %lldx%lldx%lld, %zu warning(s)\n",
                         static_cast<long long>(read.volume.dims().x),
                         static_cast<long long>(read.volume.dims().y),
                         static_cast<long long>(read.volume.dims().z), read.warnings.size());
    } catch (const fovea::InputError& e) {
        // The loader's answer to bad input.
        if (verbose)
            std::fprintf(stderr, "refused: %s\n", e.what());
    }
    return 0;
}
