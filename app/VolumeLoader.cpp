#include "VolumeLoader.h"

#include "DicomLoader.h"
#include "Phantom.h"
#include "VolumeFileReader.h"

#include <QFileInfo>

namespace fovea {

LoadedVolume loadVolume(const QString& spec, const std::atomic<bool>* cancel) {
    LoadedVolume loaded;
    if (spec.startsWith("phantom:")) {
        const QString name = spec.mid(8);
        const auto size = phantomSizeFromName(name.toStdString());
        if (!size)
            throw InputError(QStringLiteral("unknown phantom \"%1\" (known: tiny, cenovix, vhf)")
                                 .arg(name)
                                 .toStdString());
        Volume v = makePhantom(*size, cancel);
        if (v.isEmpty())
            throw InputError("loading was cancelled");
        loaded.volume = std::make_shared<const Volume>(std::move(v));
        return loaded;
    }
    const QFileInfo info(spec);
    if (!info.exists())
        throw InputError(QStringLiteral("%1: no such file or folder").arg(spec).toStdString());
    if (info.isFile() && isVolumeFileName(spec.toStdString())) {
        VolumeFile file = readVolumeFile(spec.toStdString());
        loaded.volume = std::make_shared<const Volume>(std::move(file.volume));
        for (const auto& w : file.warnings)
            loaded.warnings.append(QString::fromStdString(w));
        return loaded;
    }
    // Anything else is DICOM: a file, a folder (searched recursively) or a DICOMDIR.
    DicomVolume dicom = openDicom(spec.toStdString(), {}, {}, cancel);
    loaded.volume = std::make_shared<const Volume>(std::move(dicom.volume));
    for (const auto& w : dicom.warnings)
        loaded.warnings.append(QString::fromStdString(w));
    return loaded;
}

} // namespace fovea
