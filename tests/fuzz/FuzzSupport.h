#pragma once
// What the fuzz targets share: a private scratch folder, files written into
// it, and the limits every target runs under (inputs capped at 1 MiB, the
// loaders at 256 MiB of memory, so a declared size is refused, not
// allocated: libFuzzer's -rss_limit_mb is 2048).
#include "Volume.h"

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

namespace fovea::fuzz {

inline constexpr size_t MaxInputBytes = size_t(1) << 20;

inline void limitLoaderMemory() {
    static const bool done = [] {
        setMemoryLimitBytes(int64_t(256) << 20);
        return true;
    }();
    (void)done;
}

// A folder of this process's own, made once and removed at exit.
inline const std::filesystem::path& scratchFolder() {
    static const std::filesystem::path folder = [] {
        std::string pattern = (std::filesystem::temp_directory_path() / "fovea-fuzz-XXXXXX").string();
        if (!::mkdtemp(pattern.data()))
            std::abort();
        static const std::string made = pattern;
        std::atexit([] {
            std::error_code ec;
            std::filesystem::remove_all(made, ec);
        });
        return std::filesystem::path(pattern);
    }();
    return folder;
}

// Writes the bytes to `name` in the scratch folder, replacing what was there.
inline std::string writeScratch(const std::string& name, const uint8_t* data, size_t size) {
    const std::filesystem::path path = scratchFolder() / name;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    if (!out)
        std::abort();
    return path.string();
}

} // namespace fovea::fuzz
