#include "DicomWriter.h"

#include "DicomCodecs.h"
#include "DicomJpeg2000.h"

#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcrlerp.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmdata/dcxfer.h>
#include <dcmtk/dcmjpeg/djrplol.h>
#include <dcmtk/dcmjpls/djrparam.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numeric>
#include <random>

namespace fovea {
namespace {

// DS values are at most 16 characters.
std::string decimal(double v) {
    char buf[40];
    for (int precision = 12; precision > 1; --precision) {
        std::snprintf(buf, sizeof buf, "%.*g", precision, v);
        if (std::strlen(buf) <= 16)
            break;
    }
    return buf;
}

std::string decimals(std::initializer_list<double> values) {
    std::string s;
    for (double v : values) {
        if (!s.empty())
            s += '\\';
        s += decimal(v);
    }
    return s;
}

std::string newUid(const char* root) {
    char buf[100];
    return dcmGenerateUniqueIdentifier(buf, root);
}

E_TransferSyntax dcmtkSyntax(DicomTransferSyntax s) {
    switch (s) {
    case DicomTransferSyntax::ExplicitLittle: return EXS_LittleEndianExplicit;
    case DicomTransferSyntax::ImplicitLittle: return EXS_LittleEndianImplicit;
    case DicomTransferSyntax::ExplicitBig: return EXS_BigEndianExplicit;
    case DicomTransferSyntax::JpegLossless: return EXS_JPEGProcess14SV1;
    case DicomTransferSyntax::JpegLsLossless: return EXS_JPEGLSLossless;
    case DicomTransferSyntax::Rle: return EXS_RLELossless;
    case DicomTransferSyntax::Jpeg2000Lossless: return EXS_JPEG2000LosslessOnly;
    }
    return EXS_LittleEndianExplicit;
}

bool isCompressed(DicomTransferSyntax s) {
    return s == DicomTransferSyntax::JpegLossless || s == DicomTransferSyntax::JpegLsLossless ||
           s == DicomTransferSyntax::Rle || s == DicomTransferSyntax::Jpeg2000Lossless;
}

void check(OFCondition status, const std::string& what) {
    if (status.bad())
        throw InputError(what + ": " + status.text());
}

// The stored words and rescale of one storage choice.
struct PixelEncoding {
    bool isSigned = true;
    int bitsStored = 16;
    double slope = 1, intercept = 0;
    uint16_t junk = 0; // set in the bits above BitsStored

    double rawWord(double value) const { return (value - intercept) / slope; }
    uint16_t word(double value) const {
        const long raw = std::lround(rawWord(value));
        return uint16_t(uint16_t(raw) | junk);
    }
    bool identity() const { return slope == 1 && intercept == 0; }
};

std::pair<double, double> valueRange(const Volume& v) {
    const auto [lo, hi] = std::minmax_element(v.data(), v.data() + v.voxelCount());
    return {v.valueMap.toValue(*lo), v.valueMap.toValue(*hi)};
}

// Every voxel must become a whole word in [0, 65535]: the writer makes test
// data, and a value it rounded would make a round trip look wrong.
PixelEncoding unsigned16For(const Volume& v, const DicomWriteOptions& o) {
    PixelEncoding e;
    e.isSigned = false;
    e.slope = o.rescaleSlope;
    e.intercept = o.rescaleIntercept;
    if (!(e.slope > 0) || !std::isfinite(e.intercept))
        throw InputError("the rescale slope must be positive and the intercept finite");
    const auto [low, high] = valueRange(v);
    if (e.rawWord(low) < -1e-9 || e.rawWord(high) > 65535 + 1e-9)
        throw InputError("the volume's values do not fit 16 unsigned bits under the rescale");
    for (int64_t i = 0; i < v.voxelCount(); ++i) {
        const double raw = e.rawWord(v.valueMap.toValue(v.data()[i]));
        if (std::abs(raw - std::round(raw)) > 1e-9)
            throw InputError("a value of the volume is no whole multiple of the rescale slope");
    }
    return e;
}

PixelEncoding encodingFor(const Volume& v, const DicomWriteOptions& o) {
    PixelEncoding e;
    if (o.storage == DicomPixelStorage::Signed16)
        return e;
    if (o.storage == DicomPixelStorage::Unsigned16)
        return unsigned16For(v, o);
    const auto [low, high] = valueRange(v);
    if (high - low > 4095)
        throw InputError("the volume's range does not fit 12 unsigned bits");
    e.isSigned = false;
    e.bitsStored = 12;
    e.intercept = low;
    e.junk = isCompressed(o.syntax) ? 0 : 0xA000;
    return e;
}

bool isMr(const DicomWriteOptions& o) { return o.modality == DicomModality::MR; }

struct SeriesIds {
    std::string study, series, frameOfReference;
};

void putCommon(DcmDataset& ds, const Volume& v, const DicomWriteOptions& o, const SeriesIds& ids,
               const PixelEncoding& e) {
    ds.putAndInsertString(DCM_SpecificCharacterSet, "ISO_IR 100");
    ds.putAndInsertString(DCM_PatientName, o.patientName.c_str());
    ds.putAndInsertString(DCM_PatientID, o.patientId.c_str());
    ds.putAndInsertString(DCM_PatientBirthDate, o.patientBirthDate.c_str());
    ds.putAndInsertString(DCM_StudyInstanceUID, ids.study.c_str());
    ds.putAndInsertString(DCM_StudyDate, o.studyDate.c_str());
    ds.putAndInsertString(DCM_StudyDescription, o.studyDescription.c_str());
    ds.putAndInsertString(DCM_SeriesInstanceUID, ids.series.c_str());
    ds.putAndInsertString(DCM_FrameOfReferenceUID, ids.frameOfReference.c_str());
    ds.putAndInsertString(DCM_Modality, isMr(o) ? "MR" : "CT");
    ds.putAndInsertString(DCM_SeriesDescription, o.description.c_str());
    ds.putAndInsertString(DCM_SeriesNumber, std::to_string(o.seriesNumber).c_str());
    ds.putAndInsertString(DCM_Manufacturer, "Fovea test-data writer");
    ds.putAndInsertUint16(DCM_SamplesPerPixel, 1);
    ds.putAndInsertString(DCM_PhotometricInterpretation, "MONOCHROME2");
    ds.putAndInsertUint16(DCM_Rows, Uint16(v.dims().y));
    ds.putAndInsertUint16(DCM_Columns, Uint16(v.dims().x));
    ds.putAndInsertUint16(DCM_BitsAllocated, 16);
    ds.putAndInsertUint16(DCM_BitsStored, Uint16(e.bitsStored));
    ds.putAndInsertUint16(DCM_HighBit, Uint16(e.bitsStored - 1));
    ds.putAndInsertUint16(DCM_PixelRepresentation, e.isSigned ? 1 : 0);
}

// The (classic) MR Image module's required attributes: a 3D gradient-echo acquisition.
void putMrAcquisition(DcmDataset& ds, const Volume& v) {
    ds.putAndInsertString(DCM_ScanningSequence, "GR");
    ds.putAndInsertString(DCM_SequenceVariant, "SP");
    ds.putAndInsertString(DCM_ScanOptions, "");
    ds.putAndInsertString(DCM_MRAcquisitionType, "3D");
    ds.putAndInsertString(DCM_RepetitionTime, "8.1");
    ds.putAndInsertString(DCM_EchoTime, "3.7");
    ds.putAndInsertString(DCM_EchoTrainLength, "1");
    ds.putAndInsertString(DCM_MagneticFieldStrength, "3");
    ds.putAndInsertString(DCM_ImagedNucleus, "1H");
    ds.putAndInsertString(DCM_SpacingBetweenSlices, decimal(v.spacing.z).c_str());
}

std::string orientationOf(const Volume& v) {
    const Vec3 r = v.direction.column(0), c = v.direction.column(1);
    return decimals({r.x, r.y, r.z, c.x, c.y, c.z});
}

Vec3 slicePosition(const Volume& v, const DicomWriteOptions& o, int64_t k) {
    const double along = double(k) * v.spacing.z;
    const double drift = along * std::tan(o.gantryTiltDegrees * M_PI / 180.0);
    return v.origin + along * v.direction.column(2) + drift * v.direction.column(1);
}

std::vector<uint16_t> sliceWords(const Volume& v, int64_t k, int64_t count, const PixelEncoding& e) {
    const int64_t pixels = v.dims().x * v.dims().y;
    std::vector<uint16_t> words(size_t(pixels * count));
    const int16_t* src = v.data() + k * pixels;
    for (size_t i = 0; i < words.size(); ++i)
        words[i] = e.word(v.valueMap.toValue(src[i]));
    return words;
}

void saveAs(DcmFileFormat& file, const DicomWriteOptions& o, const std::string& path) {
    DcmDataset& ds = *file.getDataset();
    if (o.syntax == DicomTransferSyntax::Jpeg2000Lossless) {
        check(file.saveFile(path.c_str(), EXS_LittleEndianExplicit), path);
        recompressAsJpeg2000(path);
        return;
    }
    const E_TransferSyntax xfer = dcmtkSyntax(o.syntax);
    if (isCompressed(o.syntax)) {
        registerDicomEncoders();
        const DJ_RPLossless jpeg(1, 0);
        const DJLSRepresentationParameter jpegLs(0, OFTrue);
        const DcmRLERepresentationParameter rle;
        const DcmRepresentationParameter* param =
            o.syntax == DicomTransferSyntax::JpegLossless ? static_cast<const DcmRepresentationParameter*>(&jpeg)
            : o.syntax == DicomTransferSyntax::JpegLsLossless ? static_cast<const DcmRepresentationParameter*>(&jpegLs)
                                                              : &rle;
        check(ds.chooseRepresentation(xfer, param), path + ": cannot encode " + transferSyntaxName(o.syntax));
        if (!ds.canWriteXfer(xfer))
            throw InputError(path + ": cannot write " + transferSyntaxName(o.syntax));
    }
    check(file.saveFile(path.c_str(), xfer), path);
}

std::vector<int> fileNumbers(int64_t count, const DicomWriteOptions& o) {
    std::vector<int> numbers(static_cast<size_t>(count));
    std::iota(numbers.begin(), numbers.end(), 1);
    if (o.shuffleFileNames)
        std::shuffle(numbers.begin(), numbers.end(), std::mt19937(o.shuffleSeed));
    return numbers;
}

std::string fileName(const std::string& folder, const DicomWriteOptions& o, int number) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "_%05d.dcm", number);
    return (std::filesystem::path(folder) / (o.fileNamePrefix + buf)).string();
}

// CT always has a rescale (to HU); classic MR scanners write one only when
// it is not the identity.
void putClassicRescale(DcmDataset& ds, const DicomWriteOptions& o, const PixelEncoding& e) {
    if (isMr(o) && e.identity())
        return;
    ds.putAndInsertString(DCM_RescaleIntercept, decimal(e.intercept).c_str());
    ds.putAndInsertString(DCM_RescaleSlope, decimal(e.slope).c_str());
    ds.putAndInsertString(DCM_RescaleType, isMr(o) ? "US" : "HU");
}

std::vector<std::string> writeSlices(const Volume& v, const std::string& folder, const DicomWriteOptions& o,
                                     const SeriesIds& ids, const PixelEncoding& e) {
    std::vector<std::string> written;
    const std::vector<int> numbers = fileNumbers(v.dims().z, o);
    for (int64_t k = 0; k < v.dims().z; ++k) {
        if (k == o.omitSlice)
            continue;
        DcmFileFormat file;
        DcmDataset& ds = *file.getDataset();
        putCommon(ds, v, o, ids, e);
        if (isMr(o))
            putMrAcquisition(ds, v);
        ds.putAndInsertString(DCM_SOPClassUID, isMr(o) ? UID_MRImageStorage : UID_CTImageStorage);
        ds.putAndInsertString(DCM_SOPInstanceUID, newUid(SITE_INSTANCE_UID_ROOT).c_str());
        ds.putAndInsertString(DCM_ImageType, "ORIGINAL\\PRIMARY\\AXIAL");
        ds.putAndInsertString(DCM_InstanceNumber, std::to_string(k + 1).c_str());
        const Vec3 p = slicePosition(v, o, k);
        ds.putAndInsertString(DCM_ImagePositionPatient, decimals({p.x, p.y, p.z}).c_str());
        ds.putAndInsertString(DCM_ImageOrientationPatient, orientationOf(v).c_str());
        ds.putAndInsertString(DCM_PixelSpacing, decimals({v.spacing.y, v.spacing.x}).c_str());
        ds.putAndInsertString(DCM_SliceThickness, decimal(v.spacing.z).c_str());
        putClassicRescale(ds, o, e);
        const std::vector<uint16_t> words = sliceWords(v, k, 1, e);
        check(ds.putAndInsertUint16Array(DCM_PixelData, words.data(), Uint32(words.size())), "pixel data");
        written.push_back(fileName(folder, o, numbers[size_t(k)]));
        saveAs(file, o, written.back());
    }
    return written;
}

constexpr const char* EnhancedImageType = "ORIGINAL\\PRIMARY\\VOLUME\\NONE";

DcmItem* newItem(DcmItem& parent, const DcmTagKey& sequence) {
    DcmItem* item = nullptr;
    check(parent.findOrCreateSequenceItem(sequence, item, -2), "functional group");
    return item;
}

void putPixelValueTransformation(DcmItem& group, const DicomWriteOptions& o, const PixelEncoding& e) {
    DcmItem* transform = newItem(group, DCM_PixelValueTransformationSequence);
    transform->putAndInsertString(DCM_RescaleIntercept, decimal(e.intercept).c_str());
    transform->putAndInsertString(DCM_RescaleSlope, decimal(e.slope).c_str());
    transform->putAndInsertString(DCM_RescaleType, isMr(o) ? "US" : "HU");
}

// What Philips and others add to Enhanced MR: the same linear map to
// "real world" values, in arbitrary units. The loader uses the rescale.
void putRealWorldValueMapping(DcmItem& group, const PixelEncoding& e) {
    DcmItem* mapping = newItem(group, DCM_RealWorldValueMappingSequence);
    mapping->putAndInsertString(DCM_LUTExplanation, "Fovea phantom intensity");
    mapping->putAndInsertString(DCM_LUTLabel, "FOVEA_MR");
    mapping->putAndInsertUint16(DCM_RealWorldValueFirstValueMapped, 0);
    mapping->putAndInsertUint16(DCM_RealWorldValueLastValueMapped, 65535);
    mapping->putAndInsertFloat64(DCM_RealWorldValueIntercept, e.intercept);
    mapping->putAndInsertFloat64(DCM_RealWorldValueSlope, e.slope);
    DcmItem* units = newItem(*mapping, DCM_MeasurementUnitsCodeSequence);
    units->putAndInsertString(DCM_CodeValue, "1");
    units->putAndInsertString(DCM_CodingSchemeDesignator, "UCUM");
    units->putAndInsertString(DCM_CodeMeaning, "no units");
}

// The Enhanced MR Image module's (and MR Image Frame Type macro's) Type 1
// description of what the pixels are: a plain magnitude T1 volume.
void putMrPixelCharacteristics(DcmItem& item) {
    item.putAndInsertString(DCM_PixelPresentation, "MONOCHROME");
    item.putAndInsertString(DCM_VolumetricProperties, "VOLUME");
    item.putAndInsertString(DCM_VolumeBasedCalculationTechnique, "NONE");
    item.putAndInsertString(DCM_ComplexImageComponent, "MAGNITUDE");
    item.putAndInsertString(DCM_AcquisitionContrast, "T1");
}

// Shared Functional Groups: orientation, pixel measures and (unless per
// frame) the rescale, as scanners write them.
void putSharedGroups(DcmDataset& ds, const Volume& v, const DicomWriteOptions& o, const PixelEncoding& e) {
    DcmItem* shared = newItem(ds, DCM_SharedFunctionalGroupsSequence);
    newItem(*shared, DCM_PlaneOrientationSequence)
        ->putAndInsertString(DCM_ImageOrientationPatient, orientationOf(v).c_str());
    DcmItem* measures = newItem(*shared, DCM_PixelMeasuresSequence);
    measures->putAndInsertString(DCM_PixelSpacing, decimals({v.spacing.y, v.spacing.x}).c_str());
    measures->putAndInsertString(DCM_SliceThickness, decimal(v.spacing.z).c_str());
    if (isMr(o)) {
        DcmItem* frameType = newItem(*shared, DCM_MRImageFrameTypeSequence);
        frameType->putAndInsertString(DCM_FrameType, EnhancedImageType);
        putMrPixelCharacteristics(*frameType);
        putRealWorldValueMapping(*shared, e);
    }
    if (!o.perFrameRescale)
        putPixelValueTransformation(*shared, o, e);
}

// Per-frame Functional Groups: where each frame is (and, if asked, its rescale).
void putPerFrameGroups(DcmDataset& ds, const Volume& v, const DicomWriteOptions& o, const PixelEncoding& e) {
    for (int64_t k = 0; k < v.dims().z; ++k) {
        DcmItem* frame = newItem(ds, DCM_PerFrameFunctionalGroupsSequence);
        DcmItem* content = newItem(*frame, DCM_FrameContentSequence);
        content->putAndInsertString(DCM_StackID, "1");
        content->putAndInsertUint32(DCM_InStackPositionNumber, Uint32(k + 1));
        const Uint32 index[2] = {1, Uint32(k + 1)};
        content->putAndInsertUint32Array(DCM_DimensionIndexValues, index, 2);
        const Vec3 p = slicePosition(v, o, k);
        newItem(*frame, DCM_PlanePositionSequence)
            ->putAndInsertString(DCM_ImagePositionPatient, decimals({p.x, p.y, p.z}).c_str());
        if (o.perFrameRescale)
            putPixelValueTransformation(*frame, o, e);
    }
}

std::vector<std::string> writeEnhanced(const Volume& v, const std::string& folder, const DicomWriteOptions& o,
                                       const SeriesIds& ids, const PixelEncoding& e) {
    DcmFileFormat file;
    DcmDataset& ds = *file.getDataset();
    putCommon(ds, v, o, ids, e);
    if (isMr(o)) {
        // The MR Image and Spectroscopy Instance macro and the Enhanced MR Image module.
        ds.putAndInsertString(DCM_ResonantNucleus, "1H");
        ds.putAndInsertString(DCM_MagneticFieldStrength, "3");
        ds.putAndInsertString(DCM_KSpaceFiltering, "NONE");
        putMrPixelCharacteristics(ds);
    }
    ds.putAndInsertString(DCM_SOPClassUID, isMr(o) ? UID_EnhancedMRImageStorage : UID_EnhancedCTImageStorage);
    ds.putAndInsertString(DCM_SOPInstanceUID, newUid(SITE_INSTANCE_UID_ROOT).c_str());
    ds.putAndInsertString(DCM_ImageType, EnhancedImageType);
    ds.putAndInsertString(DCM_InstanceNumber, "1");
    ds.putAndInsertString(DCM_NumberOfFrames, std::to_string(v.dims().z).c_str());
    putSharedGroups(ds, v, o, e);
    putPerFrameGroups(ds, v, o, e);
    const std::vector<uint16_t> words = sliceWords(v, 0, v.dims().z, e);
    check(ds.putAndInsertUint16Array(DCM_PixelData, words.data(), Uint32(words.size())), "pixel data");
    const std::string path = fileName(folder, o, 1);
    saveAs(file, o, path);
    return {path};
}

} // namespace

std::string transferSyntaxName(DicomTransferSyntax syntax) {
    switch (syntax) {
    case DicomTransferSyntax::ExplicitLittle: return "explicit-le";
    case DicomTransferSyntax::ImplicitLittle: return "implicit-le";
    case DicomTransferSyntax::ExplicitBig: return "explicit-be";
    case DicomTransferSyntax::JpegLossless: return "jpeg-lossless";
    case DicomTransferSyntax::JpegLsLossless: return "jpeg-ls-lossless";
    case DicomTransferSyntax::Rle: return "rle";
    case DicomTransferSyntax::Jpeg2000Lossless: return "jpeg2000-lossless";
    }
    return "?";
}

std::string transferSyntaxUid(DicomTransferSyntax syntax) { return DcmXfer(dcmtkSyntax(syntax)).getXferID(); }

std::vector<std::string> writeDicomSeries(const Volume& volume, const std::string& folder,
                                          const DicomWriteOptions& options) {
    if (volume.isEmpty())
        throw InputError("cannot write an empty volume as DICOM");
    if (volume.dims().x > 65535 || volume.dims().y > 65535)
        throw InputError("DICOM images are at most 65535 pixels wide");
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
    const SeriesIds ids{options.studyUid.empty() ? newUid(SITE_STUDY_UID_ROOT) : options.studyUid,
                        options.seriesUid.empty() ? newUid(SITE_SERIES_UID_ROOT) : options.seriesUid,
                        newUid(SITE_INSTANCE_UID_ROOT)};
    const PixelEncoding encoding = encodingFor(volume, options);
    return options.multiFrame ? writeEnhanced(volume, folder, options, ids, encoding)
                              : writeSlices(volume, folder, options, ids, encoding);
}

} // namespace fovea
