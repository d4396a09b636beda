#pragma once

// Every element of one DICOM file, as a tag viewer lists it (the app's
// dicomTagsDock). The file is checked as the header scan checks it (a
// regular file, DICOM, sequences nested within what DCMTK survives), and
// long values (pixel data, private blobs) stay on disk.

#include <string>
#include <vector>

namespace fovea {

struct DicomTagRow {
    std::string tag;   // "(0010,0010)"
    std::string vr;    // "PN"
    std::string name;  // "PatientName" (DCMTK's dictionary; "Unknown Tag & Data" for a private one)
    std::string value; // at most MaxValueChars; "(n bytes)" for one left on disk
    int depth = 0;     // 0: the dataset's own, 1 and up: inside sequences
};

struct DicomTagList {
    std::vector<DicomTagRow> rows; // the meta header's first, then the dataset's, in file order
    std::string error;             // one line when the file could not be read (rows then empty)
    bool truncated = false;        // more than MaxRows elements: the first MaxRows
};

inline constexpr size_t MaxTagRows = 20000;
inline constexpr size_t MaxValueChars = 160;

DicomTagList readDicomTags(const std::string& path);

} // namespace fovea
