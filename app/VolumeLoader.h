#pragma once

#include "DicomLoader.h"
#include "Volume.h"

#include <QString>
#include <QStringList>

#include <atomic>
#include <memory>

namespace fovea {

// Whose images these are, for the views' corners and the window title.
struct StudyLabel {
    QString patientName, patientId, patientSex, patientBirthDate; // DICOM's words (PN "Doe^Jane", DA "YYYYMMDD")
    QString studyDate, studyDescription, seriesDescription, modality;
    double sliceThicknessMm = 0; // 0: not given
};

struct LoadedVolume {
    std::shared_ptr<const Volume> volume;
    QStringList warnings;
    QString seriesUid; // the DICOM series loaded; empty for phantoms and volume files
    QString modality;  // the DICOM series' modality ("CT", "MR", ...); empty for phantoms and volume files
    CacheUse cache = CacheUse::None; // beyond the memory budget: built into, or reused from, the volume cache
    StudyLabel study; // DICOM: its header's; a phantom: its own made-up patient; a volume file: its name
    QStringList slicePaths; // DICOM: the file of each z index (for the tag dock); else empty
};

struct LoadOptions {
    QString seriesUid;                         // DICOM: this series, else the one with the most slices
    LoadProgress progress;                     // slices decoded, generated or checked, from the loading threads
    const std::atomic<bool>* cancel = nullptr; // phantoms and DICOM stop soon after it turns true
};

// Opens what a scene's "volume" or the command line names: "phantom:NAME",
// a NRRD / MetaImage / NIfTI file, or a DICOM file, folder or DICOMDIR (the
// series with the most slices). Throws InputError with a one-line reason.
LoadedVolume loadVolume(const QString& spec, const std::atomic<bool>* cancel = nullptr);
LoadedVolume loadVolume(const QString& spec, const LoadOptions& options);

// Decodes one series of a scan already made (e.g. the one a user picked).
LoadedVolume loadScannedSeries(const DicomSeries& series, const LoadProgress& progress = {},
                               const std::atomic<bool>* cancel = nullptr);

// Whether `spec` is loaded without a DICOM scan: a phantom or a volume file.
bool isPhantomOrVolumeFile(const QString& spec);

} // namespace fovea
