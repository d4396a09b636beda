#include "VolumeLoader.h"

#include "Phantom.h"
#include "VolumeFileReader.h"

#include <QFileInfo>

namespace fovea {
namespace {

LoadedVolume loadPhantom(const QString& name, const std::atomic<bool>* cancel, const LoadProgress& progress) {
    const auto size = phantomSizeFromName(name.toStdString());
    if (!size)
        throw InputError(
            QStringLiteral("unknown phantom \"%1\" (known: tiny, cenovix, vhf, giant)").arg(name).toStdString());
    LoadedVolume loaded;
    Volume v = makePhantom(*size, cancel, &loaded.cache, progress);
    if (v.isEmpty())
        throw InputError("loading was cancelled");
    loaded.volume = std::make_shared<const Volume>(std::move(v));
    // A made-up patient, so that the corners and the title show what a study would.
    const QString title = QString::fromStdString(phantomName(*size));
    loaded.study = {"Phantom^" + title.left(1).toUpper() + title.mid(1), "phantom:" + title, "O", {}, {}, "Fovea torso phantom", title,
                    "CT", 0};
    return loaded;
}

LoadedVolume fromDicom(DicomVolume dicom) {
    LoadedVolume loaded;
    loaded.volume = std::make_shared<const Volume>(std::move(dicom.volume));
    for (const auto& w : dicom.warnings)
        loaded.warnings.append(QString::fromStdString(w));
    loaded.seriesUid = QString::fromStdString(dicom.seriesUid);
    loaded.modality = QString::fromStdString(dicom.modality);
    loaded.cache = dicom.cache;
    auto q = [](const std::string& s) { return QString::fromStdString(s); };
    loaded.study = {q(dicom.study.patientName), q(dicom.study.patientId),   q(dicom.study.patientSex),
                    q(dicom.study.patientBirthDate), q(dicom.study.studyDate), q(dicom.study.studyDescription),
                    q(dicom.description), loaded.modality, dicom.sliceThickness};
    for (const std::string& path : dicom.slicePaths)
        loaded.slicePaths << q(path);
    return loaded;
}

} // namespace

bool isPhantomOrVolumeFile(const QString& spec) {
    return spec.startsWith("phantom:") ||
           (QFileInfo(spec).isFile() && isVolumeFileName(spec.toStdString()));
}

LoadedVolume loadVolume(const QString& spec, const std::atomic<bool>* cancel) {
    LoadOptions options;
    options.cancel = cancel;
    return loadVolume(spec, options);
}

LoadedVolume loadVolume(const QString& spec, const LoadOptions& options) {
    if (spec.startsWith("phantom:"))
        return loadPhantom(spec.mid(8), options.cancel, options.progress);
    const QFileInfo info(spec);
    if (!info.exists())
        throw InputError(QStringLiteral("%1: no such file or folder").arg(spec).toStdString());
    if (info.isFile() && isVolumeFileName(spec.toStdString())) {
        VolumeFile file = readVolumeFile(spec.toStdString(), options.progress);
        LoadedVolume loaded;
        loaded.volume = std::make_shared<const Volume>(std::move(file.volume));
        loaded.cache = file.cache;
        loaded.study.seriesDescription = info.fileName();
        for (const auto& w : file.warnings)
            loaded.warnings.append(QString::fromStdString(w));
        return loaded;
    }
    // Anything else is DICOM: a file, a folder (searched recursively) or a DICOMDIR.
    return fromDicom(openDicom(spec.toStdString(), options.seriesUid.toStdString(), options.progress, options.cancel));
}

LoadedVolume loadScannedSeries(const DicomSeries& series, const LoadProgress& progress,
                               const std::atomic<bool>* cancel) {
    return fromDicom(loadDicomSeries(series, progress, cancel));
}

} // namespace fovea
