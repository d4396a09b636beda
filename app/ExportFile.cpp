#include "ExportFile.h"

#include "ImageFile.h"
#include "SecondaryCapture.h"

#include <QFileInfo>
#include <vector>

namespace fovea {

QString describeScene(const Scene& scene, const StudyLabel& study) {
    QStringList parts;
    parts << renderModeName(scene.mode) << QString::fromLatin1(blendName(scene.blend));
    if (!isProjection(scene.blend)) {
        parts << (scene.classification == Classification::Post ? QStringLiteral("post-classified")
                                                               : QStringLiteral("pre-integrated"));
        parts << (scene.shading.enabled ? QStringLiteral("shaded") : QStringLiteral("unshaded"));
    }
    if (const auto w = scene.tf.windowLevel())
        parts << QStringLiteral("TF window %1/%2").arg(w->level).arg(w->width);
    else
        parts << QStringLiteral("TF of %1 opacity points").arg(scene.tf.opacityPoints().size());
    if (scene.hasLens())
        parts << QStringLiteral("lens in the ROI");
    if (scene.cuts.crop)
        parts << QStringLiteral("cropped");
    if (!scene.cuts.clipPlanes.empty())
        parts << QStringLiteral("%1 clip plane(s)").arg(scene.cuts.clipPlanes.size());
    parts << QStringLiteral("%1 ray(s) per pixel").arg(scene.raysPerPixel);
    const QString of = study.seriesDescription.isEmpty()
                           ? QString()
                           : QStringLiteral(" of %1").arg(study.seriesDescription);
    return QStringLiteral("Fovea volume rendering%1: %2").arg(of, parts.join(QStringLiteral(", ")));
}

bool isDicomPath(const QString& path) {
    return QFileInfo(path).suffix().compare("dcm", Qt::CaseInsensitive) == 0;
}

QString writeExport(const QImage& image, const QString& path, const Scene& scene,
                    const LoadedVolume& loaded, bool burnedInAnnotation) {
    if (!isDicomPath(path)) // a rendering is opaque: no alpha channel in the file
        return writeImageFile(image.convertToFormat(QImage::Format_RGB888), path);
    if (loaded.slicePaths.isEmpty())
        return QStringLiteral(
                   "%1 would be a DICOM Secondary Capture, which joins its source series' study; "
                   "%2 is not a DICOM series (write a .png or .tif instead)")
            .arg(path, scene.volume);
    const QImage rgb = image.convertToFormat(QImage::Format_RGB888);
    std::vector<uint8_t> pixels(size_t(rgb.width()) * size_t(rgb.height()) * 3);
    for (int y = 0; y < rgb.height(); ++y) // QImage pads its rows to 4 bytes; DICOM's are tight
        std::copy_n(rgb.constScanLine(y), size_t(rgb.width()) * 3,
                    pixels.data() + size_t(y) * size_t(rgb.width()) * 3);
    SecondaryCapture capture;
    capture.sourceFile = loaded.slicePaths.first().toStdString();
    capture.derivation = describeScene(scene, loaded.study).toStdString();
    capture.burnedInAnnotation = burnedInAnnotation;
    try {
        writeSecondaryCapture(capture, pixels.data(), rgb.width(), rgb.height(),
                              path.toStdString());
    } catch (const InputError& e) {
        return QString::fromUtf8(e.what());
    }
    return {};
}

} // namespace fovea
