#pragma once

#include "Scene.h"
#include "VolumeLoader.h"

#include <QImage>
#include <QString>
#include <vector>

namespace fovea {

// What a picture shows, in one line for a Secondary Capture's Derivation
// Description and the export's log: "Fovea volume rendering of <series>:
// hybrid, composite, post-classified, shaded, TF window 50/350, crop,
// 1 ray per pixel".
QString describeScene(const Scene& scene, const StudyLabel& study);

// Whether `path` names a DICOM file (.dcm): a Secondary Capture is written.
bool isDicomPath(const QString& path);

// Whether a movie at `path` is a folder of single-frame captures: an
// existing folder, or a name with no suffix.
bool isFolderPath(const QString& path);

// Writes `image` to `path`: a DICOM Secondary Capture in the source series'
// patient and study for a .dcm path (`loaded` must then be a DICOM series),
// else an image file (writeImageFile). Atomic either way. Returns why not,
// in plain words, empty on success.
QString writeExport(const QImage& image, const QString& path, const Scene& scene,
                    const LoadedVolume& loaded, bool burnedInAnnotation = false);

// Writes the frames (all of one size) as a movie: an MP4 (H.264 by
// Debian's `ffmpeg` program, `fps` frames a second) for a .mp4 path, a
// Multi-frame True Color Secondary Capture for a .dcm path (the source
// series' study, as writeExport), a series of single-frame captures
// (IM00001.dcm …) for a folder (isFolderPath: absent or empty, for PACS
// that show no multi-frame object). Atomic each way. Returns why not.
QString writeMovie(const std::vector<QImage>& frames, int fps, const QString& path,
                   const Scene& scene, const LoadedVolume& loaded);

} // namespace fovea
