#include "DicomJpeg2000.h"

#include "Volume.h"

#include <gdcmBoxRegion.h>
#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageReader.h>
#include <gdcmImageRegionReader.h>
#include <gdcmImageWriter.h>
#include <gdcmTrace.h>

#include <mutex>

namespace fovea {

bool isJpeg2000TransferSyntax(const std::string& uid) {
    return uid == "1.2.840.10008.1.2.4.90" || uid == "1.2.840.10008.1.2.4.91";
}

namespace {

// GDCM prints its own warnings to stderr; the loader reports problems itself.
void quietGdcm() {
    static std::once_flag once;
    std::call_once(once, [] {
        gdcm::Trace::SetWarning(false);
        gdcm::Trace::SetError(false);
        gdcm::Trace::SetDebug(false);
    });
}

} // namespace

void decodeJpeg2000Frame(const DicomFileHeader& file, int frame, void* buffer) {
    quietGdcm();
    gdcm::ImageRegionReader reader;
    reader.SetFileName(file.path.c_str());
    if (!reader.ReadInformation())
        throw InputError(file.path + ": GDCM cannot read the JPEG 2000 image");
    gdcm::BoxRegion box;
    box.SetDomain(0, unsigned(file.layout.columns - 1), 0, unsigned(file.layout.rows - 1), unsigned(frame),
                  unsigned(frame));
    reader.SetRegion(box);
    const size_t length = reader.ComputeBufferLength();
    if (length != size_t(file.layout.bytesPerFrame()))
        throw InputError(file.path + ": JPEG 2000 frame of " + std::to_string(length) + " bytes where " +
                         std::to_string(file.layout.bytesPerFrame()) + " were expected");
    if (!reader.ReadIntoBuffer(static_cast<char*>(buffer), length))
        throw InputError(file.path + ": JPEG 2000 frame " + std::to_string(frame + 1) + " could not be decoded");
}

void recompressAsJpeg2000(const std::string& path) {
    quietGdcm();
    gdcm::ImageReader reader;
    reader.SetFileName(path.c_str());
    if (!reader.Read())
        throw InputError(path + ": GDCM cannot read the file to recompress");
    gdcm::ImageChangeTransferSyntax change;
    change.SetTransferSyntax(gdcm::TransferSyntax::JPEG2000Lossless);
    change.SetInput(reader.GetImage());
    if (!change.Change())
        throw InputError(path + ": GDCM cannot encode JPEG 2000");
    gdcm::ImageWriter writer;
    writer.SetFileName(path.c_str());
    writer.SetFile(reader.GetFile());
    writer.SetImage(change.GetOutput());
    if (!writer.Write())
        throw InputError(path + ": cannot write the JPEG 2000 file");
}

} // namespace fovea
