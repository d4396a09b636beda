#pragma once

#include "Volume.h"

#include <QString>
#include <QStringList>

#include <atomic>
#include <memory>

namespace fovea {

struct LoadedVolume {
    std::shared_ptr<const Volume> volume;
    QStringList warnings;
};

// Opens what a scene's "volume" or the command line names: "phantom:NAME",
// a NRRD / MetaImage / NIfTI file, or a DICOM file, folder or DICOMDIR (the
// series with the most slices). Throws InputError with a one-line reason.
LoadedVolume loadVolume(const QString& spec, const std::atomic<bool>* cancel = nullptr);

} // namespace fovea
