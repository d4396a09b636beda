#pragma once

#include "Scene.h"
#include "VolumeLoader.h"

#include <QImage>
#include <QString>

namespace fovea {

// What a picture shows, in one line for a Secondary Capture's Derivation
// Description and the export's log: "Fovea volume rendering of <series>:
// hybrid, composite, post-classified, shaded, TF window 50/350, crop,
// 1 ray per pixel".
QString describeScene(const Scene& scene, const StudyLabel& study);

// Whether `path` names a DICOM file (.dcm): a Secondary Capture is written.
bool isDicomPath(const QString& path);

// Writes `image` to `path`: a DICOM Secondary Capture in the source series'
// patient and study for a .dcm path (`loaded` must then be a DICOM series),
// else an image file (writeImageFile). Atomic either way. Returns why not,
// in plain words, empty on success.
QString writeExport(const QImage& image, const QString& path, const Scene& scene,
                    const LoadedVolume& loaded, bool burnedInAnnotation = false);

} // namespace fovea
