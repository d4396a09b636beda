// Fuzzes the NRRD / MetaImage / NIfTI loader: the first byte picks the file
// name's extension, the rest is the file. InputError is the expected answer
// to bad input; any other exception, a crash or a sanitizer report is a
// finding. The memory cap makes big declared volumes a refusal rather than
// an allocation, so the fuzzer measures parsing, not the allocator.
#include "VolumeFileReader.h"

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <itkObject.h>
#include <string>
#include <unistd.h>

namespace {

constexpr size_t MaxInputBytes = size_t(1) << 20;
constexpr std::array<const char*, 5> Extensions = {".mha", ".mhd", ".nrrd", ".nhdr", ".nii"};

// One folder per process (parallel fuzzing jobs share /tmp), removed at exit.
const std::filesystem::path& workFolder() {
    static const std::filesystem::path folder = [] {
        auto p = std::filesystem::temp_directory_path() /
                 ("fovea-fuzz-volume-" + std::to_string(::getpid()));
        std::filesystem::create_directories(p);
        std::atexit([] {
            std::error_code ec;
            std::filesystem::remove_all(workFolder(), ec);
        });
        return p;
    }();
    return folder;
}

void initialiseOnce() {
    static const bool done = [] {
        fovea::setMemoryLimitBytes(int64_t(256) << 20);
        itk::Object::GlobalWarningDisplayOff(); // ITK's warnings would drown the fuzzer's output
        return true;
    }();
    (void)done;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    initialiseOnce();
    if (size < 1 || size > MaxInputBytes)
        return 0;
    const std::filesystem::path file =
        workFolder() / (std::string("input") + Extensions[data[0] % Extensions.size()]);
    {
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
    }
    // FUZZ_VOLUME_VERBOSE=1 says what each input got, to check a seed does what it is meant to.
    static const bool verbose = std::getenv("FUZZ_VOLUME_VERBOSE") != nullptr;
    try {
        const fovea::VolumeFile read = fovea::readVolumeFile(file.string());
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
