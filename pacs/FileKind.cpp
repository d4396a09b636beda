#include "FileKind.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <filesystem>

namespace fovea {

FileKind kindOf(const std::string& path) {
    DcmMetaInfo meta;
    FileKind kind;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        kind.error = std::filesystem::exists(path, ec)
                         ? "not a regular file (a FIFO, a device, a folder)"
                         : "no such file";
        return kind;
    }
    if (meta.loadFile(path.c_str()).bad()) {
        kind.error = "not a DICOM file with a meta header (Part 10)";
        return kind;
    }
    OFString sop, instance, syntax;
    meta.findAndGetOFString(DCM_MediaStorageSOPClassUID, sop);
    meta.findAndGetOFString(DCM_MediaStorageSOPInstanceUID, instance);
    meta.findAndGetOFString(DCM_TransferSyntaxUID, syntax);
    if (sop.empty() || syntax.empty())
        kind.error = "its meta header names no SOP class or transfer syntax";
    kind.sopClass = sop.c_str();
    kind.sopInstance = instance.c_str();
    kind.transferSyntax = syntax.c_str();
    return kind;
}

} // namespace fovea
