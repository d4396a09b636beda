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
// or a NRRD / MetaImage / NIfTI file. Throws InputError with a one-line reason
// (DICOM series arrive with the DICOM import issue and are refused by name).
LoadedVolume loadVolume(const QString& spec, const std::atomic<bool>* cancel = nullptr);

} // namespace fovea
