// The DICOM JSON of QIDO-RS and STOW-RS answers (DicomJson.h) on
// arbitrary bytes: a PacsError or records, never a crash; every record
// holds exactly the keywords asked for.
#include "DicomJson.h"
#include "FuzzRequire.h"

#include <cstddef>
#include <cstdint>

using namespace fovea;
using fuzz::require;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const QByteArray json(reinterpret_cast<const char*>(data), qsizetype(size));
    const std::vector<std::string> keys{"PatientName", "StudyInstanceUID",
                                        "NumberOfStudyRelatedSeries", "NoSuchKeyword"};
    try {
        const auto records = recordsFromDicomJson(json, keys, "the fuzzer", 100);
        require(records.size() <= 100);
        for (const DicomRecord& r : records)
            require(r.size() == keys.size() && r.at("NoSuchKeyword").empty());
    } catch (const PacsError&) {
    }
    try {
        stowOutcome(json, "1.2.3");
        stowOutcome(json, "");
    } catch (const PacsError&) {
    }
    return 0;
}
