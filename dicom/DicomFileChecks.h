#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace fovea {

// Checks on a file's raw bytes, made before (or beside) DCMTK's parser.

// Empty string when the file looks like DICOM (a "DICM" marker, or a bare
// dataset starting with group 0008) and nests sequences no deeper than
// DCMTK's recursive parser can survive; else the one-line reason.
std::string sniffFile(const std::string& path);

// The same two checks on the first `size` bytes of a file (all of them, or a
// prefix): whether they start like DICOM, and whether they nest too deeply.
// A prefix that passes says nothing about the bytes after it, so DCMTK may
// then parse only the prefix.
std::string sniffBytes(const unsigned char* bytes, size_t size);

} // namespace fovea
