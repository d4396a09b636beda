#include "SecondaryCapture.h"

#include "DicomFileChecks.h"
#include "DicomPrefix.h"
#include "Volume.h"

#include <QFile>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <fcntl.h>
#include <unistd.h>
#include <utility>

namespace fovea {
namespace {

// The Patient and General Study modules' attributes a PACS files a study by.
const DcmTagKey Copied[] = {
    DCM_SpecificCharacterSet,
    DCM_PatientName,
    DCM_PatientID,
    DCM_IssuerOfPatientID,
    DCM_PatientBirthDate,
    DCM_PatientSex,
    DCM_StudyInstanceUID,
    DCM_StudyDate,
    DCM_StudyTime,
    DCM_AccessionNumber,
    DCM_ReferringPhysicianName,
    DCM_StudyID,
    DCM_StudyDescription,
};

std::string newUid(const char* root) {
    char buf[100];
    return dcmGenerateUniqueIdentifier(buf, root);
}

// The source's dataset, read as the tag viewer reads a file (long values stay on disk).
void readSource(const std::string& path, DcmFileFormat& file) {
    if (const std::string why = sniffFile(path); !why.empty())
        throw InputError("the source image " + path + " cannot be read: " + why);
    const OFCondition status =
        file.loadFile(path.c_str(), EXS_Unknown, EGL_noChange, HeaderReadLimit);
    if (status.bad())
        throw InputError("the source image " + path + " cannot be read: " + status.text());
    OFString study;
    if (file.getDataset()->findAndGetOFString(DCM_StudyInstanceUID, study).bad() || study.empty())
        throw InputError("the source image " + path + " names no study (no StudyInstanceUID)");
}

void put(DcmDataset& ds, const DcmTagKey& key, const std::string& value) {
    if (ds.putAndInsertString(key, value.c_str()).bad())
        throw InputError("cannot make the Secondary Capture's " +
                         std::string(DcmTag(key).getTagName()));
}

// Today's date and the time now, as DICOM's DA and TM.
std::pair<std::string, std::string> dateAndTime() {
    const std::time_t t = std::time(nullptr);
    std::tm local{};
    localtime_r(&t, &local);
    char date[16], time[16];
    std::strftime(date, sizeof date, "%Y%m%d", &local);
    std::strftime(time, sizeof time, "%H%M%S", &local);
    return {date, time};
}

// DCMTK writes the part file; then it is synced and renamed over the path.
void saveAtomically(DcmFileFormat& file, const std::string& path) {
    const std::string part = path + "." + std::to_string(::getpid()) + ".part";
    const OFCondition status = file.saveFile(part.c_str(), EXS_LittleEndianExplicit);
    int fd = status.good() ? ::open(part.c_str(), O_RDONLY | O_CLOEXEC) : -1;
    const bool synced = fd >= 0 && ::fsync(fd) == 0;
    const int error = errno;
    if (fd >= 0)
        ::close(fd);
    if (!synced || ::rename(part.c_str(), path.c_str()) != 0) {
        const std::string why =
            status.bad() ? status.text() : std::strerror(synced ? errno : error);
        ::unlink(part.c_str());
        throw InputError("cannot write " + path + ": " + why);
    }
}

} // namespace

std::string newSeriesUid() {
    return newUid(SITE_SERIES_UID_ROOT);
}

std::string writeSecondaryCapture(const SecondaryCapture& capture, const uint8_t* rgb, int width,
                                  int height, const std::string& path) {
    if (width < 1 || height < 1 || width > 65535 || height > 65535)
        throw InputError("a Secondary Capture is 1 to 65535 pixels a side, not " +
                         std::to_string(width) + "x" + std::to_string(height));
    const int64_t pixelBytes = int64_t(width) * height * 3 * int64_t(capture.frames);
    if (capture.frames < 1 ||
        pixelBytes >= (int64_t(1) << 32) - 2) // one pixel-data element: under 4 GiB
        throw InputError("a Secondary Capture of " + std::to_string(capture.frames) +
                         " frame(s) of " + std::to_string(width) + "x" + std::to_string(height) +
                         " does not fit one DICOM object");
    DcmFileFormat source;
    readSource(capture.sourceFile, source);
    DcmFileFormat out;
    DcmDataset& ds = *out.getDataset();
    for (const DcmTagKey& key : Copied)
        if (DcmElement* element = nullptr;
            source.getDataset()->findAndGetElement(key, element).good() && element)
            ds.insert(OFstatic_cast(DcmElement*, element->clone()), OFTrue);
    const std::string instance = newUid(SITE_INSTANCE_UID_ROOT);
    const bool movie = capture.frames > 1;
    put(ds, DCM_SOPClassUID,
        movie ? UID_MultiframeTrueColorSecondaryCaptureImageStorage
              : UID_SecondaryCaptureImageStorage);
    if (movie) {
        put(ds, DCM_NumberOfFrames, std::to_string(capture.frames));
        put(ds, DCM_FrameTime, std::to_string(capture.frameTimeMs));
        if (ds.putAndInsertTagKey(DCM_FrameIncrementPointer, DCM_FrameTime).bad())
            throw InputError("cannot make the Secondary Capture's FrameIncrementPointer");
    }
    put(ds, DCM_SOPInstanceUID, instance);
    put(ds, DCM_SeriesInstanceUID,
        capture.seriesUid.empty() ? newSeriesUid() : capture.seriesUid);
    put(ds, DCM_SeriesNumber, std::to_string(capture.seriesNumber));
    put(ds, DCM_InstanceNumber, std::to_string(capture.instanceNumber));
    put(ds, DCM_SeriesDescription, capture.seriesDescription);
    put(ds, DCM_Modality, "OT");
    put(ds, DCM_ConversionType, "WSD"); // a workstation made it
    put(ds, DCM_ImageType, "DERIVED\\SECONDARY");
    put(ds, DCM_DerivationDescription, capture.derivation.substr(0, 1024));
    put(ds, DCM_BurnedInAnnotation, capture.burnedInAnnotation ? "YES" : "NO");
    const auto [date, time] = dateAndTime();
    put(ds, DCM_ContentDate, date);
    put(ds, DCM_ContentTime, time);
    put(ds, DCM_Manufacturer, "Fovea");
    put(ds, DCM_PatientOrientation, "");
    put(ds, DCM_PhotometricInterpretation, "RGB");
    ds.putAndInsertUint16(DCM_SamplesPerPixel, 3);
    ds.putAndInsertUint16(DCM_PlanarConfiguration, 0);
    ds.putAndInsertUint16(DCM_Rows, Uint16(height));
    ds.putAndInsertUint16(DCM_Columns, Uint16(width));
    ds.putAndInsertUint16(DCM_BitsAllocated, 8);
    ds.putAndInsertUint16(DCM_BitsStored, 8);
    ds.putAndInsertUint16(DCM_HighBit, 7);
    ds.putAndInsertUint16(DCM_PixelRepresentation, 0);
    const auto bytes = static_cast<unsigned long>(pixelBytes);
    if (ds.putAndInsertUint8Array(DCM_PixelData, rgb, bytes).bad())
        throw InputError("cannot make the Secondary Capture's pixel data");
    saveAtomically(out, path);
    return instance;
}

} // namespace fovea
