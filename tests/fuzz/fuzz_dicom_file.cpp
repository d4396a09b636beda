// The DICOM file path as a workstation meets it: the header scan (fast
// prefix read, then the whole-file checks), the tag dock's list of every
// element, and, for an image, the decode of its pixel data into a volume. Refusals (InputError, a skip reason) are
// the expected outcome for most inputs; anything else escaping is a finding.
#include "DicomLoader.h"
#include "DicomTags.h"
#include "FuzzSupport.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace fovea;
    if (size > fuzz::MaxInputBytes)
        return 0;
    fuzz::limitLoaderMemory();
    const std::string path = fuzz::writeScratch("image.dcm", data, size);
    (void)readDicomTags(path);
    const DicomHeaderResult header = readDicomHeader(path);
    if (header.kind != DicomFileKind::Image)
        return 0;
    try {
        const DicomScan scan = scanDicom(path);
        if (const DicomSeries* series = chooseSeries(scan, {}))
            loadDicomSeries(*series);
    } catch (const InputError&) {
    }
    return 0;
}
