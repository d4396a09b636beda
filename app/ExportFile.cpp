#include "ExportFile.h"

#include "ImageFile.h"
#include "SecondaryCapture.h"

#include <QCoreApplication>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QProcess>
#include <QStandardPaths>
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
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

bool isFolderPath(const QString& path) {
    const QFileInfo info(path);
    return info.isDir() || (!info.exists() && info.suffix().isEmpty());
}

namespace {

// Frames as tight RGB rows, one after the other (QImage pads its rows to 4 bytes).
std::vector<uint8_t> tightRgb(const std::vector<QImage>& frames) {
    if (frames.empty())
        return {};
    const size_t w = size_t(frames.front().width()), h = size_t(frames.front().height());
    std::vector<uint8_t> pixels(w * h * 3 * frames.size());
    uint8_t* out = pixels.data();
    for (const QImage& frame : frames) {
        const QImage rgb = frame.convertToFormat(QImage::Format_RGB888);
        for (int y = 0; y < rgb.height(); ++y, out += w * 3)
            std::copy_n(rgb.constScanLine(y), w * 3, out);
    }
    return pixels;
}

QString captureOf(const std::vector<QImage>& frames, double frameTimeMs, const QString& path,
                  const Scene& scene, const LoadedVolume& loaded, bool burnedInAnnotation) {
    if (loaded.slicePaths.isEmpty())
        return QStringLiteral(
                   "%1 would be a DICOM Secondary Capture, which joins its source series' study; "
                   "%2 is not a DICOM series (write a .png, .tif or .mp4 instead)")
            .arg(path, scene.volume);
    const std::vector<uint8_t> pixels = tightRgb(frames); // tight: QImage pads its rows to 4 bytes
    SecondaryCapture capture;
    capture.sourceFile = loaded.slicePaths.first().toStdString();
    capture.derivation = describeScene(scene, loaded.study).toStdString();
    capture.burnedInAnnotation = burnedInAnnotation;
    capture.frames = int(frames.size());
    capture.frameTimeMs = frameTimeMs;
    try {
        writeSecondaryCapture(capture, pixels.data(), frames.front().width(),
                              frames.front().height(), path.toStdString());
    } catch (const InputError& e) {
        return QString::fromUtf8(e.what());
    }
    return {};
}

// One single-frame Secondary Capture per frame, IM00001.dcm …, all in one
// new series, written into "<dir>.<pid>.part" and renamed to `dir` once whole.
QString seriesOf(const std::vector<QImage>& frames, const QString& dir, const Scene& scene,
                 const LoadedVolume& loaded) {
    const QFileInfo target(dir);
    if (target.exists() && !(target.isDir() && QDir(dir).isEmpty(QDir::AllEntries | QDir::NoDotAndDotDot | QDir::Hidden)))
        return QStringLiteral("cannot write the movie into %1: it exists and is not an empty folder")
            .arg(dir);
    if (loaded.slicePaths.isEmpty())
        return captureOf(frames, 0, dir, scene, loaded, false); // says why, writes nothing
    const QString part = dir + QStringLiteral(".%1.part").arg(QCoreApplication::applicationPid());
    QDir(part).removeRecursively();
    if (!QDir().mkpath(part))
        return QStringLiteral("cannot make the folder %1").arg(part);
    const auto fail = [&part](const QString& why) {
        QDir(part).removeRecursively();
        return why;
    };
    SecondaryCapture capture;
    capture.sourceFile = loaded.slicePaths.first().toStdString();
    capture.derivation = describeScene(scene, loaded.study).toStdString();
    capture.seriesUid = newSeriesUid();
    for (size_t i = 0; i < frames.size(); ++i) {
        const std::vector<uint8_t> pixels = tightRgb({frames[i]});
        capture.instanceNumber = int(i) + 1;
        const QString file = QDir(part).filePath(QStringLiteral("IM%1.dcm").arg(i + 1, 5, 10, QChar('0')));
        try {
            writeSecondaryCapture(capture, pixels.data(), frames[i].width(), frames[i].height(),
                                  file.toStdString());
        } catch (const InputError& e) {
            return fail(QString::fromUtf8(e.what()));
        }
    }
    if (target.exists())
        QDir().rmdir(dir);
    if (::rename(QFile::encodeName(part).constData(), QFile::encodeName(dir).constData()) != 0)
        return fail(QStringLiteral("cannot write %1: %2")
                        .arg(dir, QString::fromLocal8Bit(std::strerror(errno))));
    return {};
}

// H.264 in MP4 through the ffmpeg program, fed raw RGB on its stdin,
// written to a part file and renamed once ffmpeg has finished whole.
QString mp4Of(const std::vector<QImage>& frames, int fps, const QString& path) {
    const QString ffmpeg = QStandardPaths::findExecutable(QStringLiteral("ffmpeg"));
    if (ffmpeg.isEmpty())
        return QStringLiteral(
                   "cannot write %1: the ffmpeg program is not installed (Debian: ffmpeg)")
            .arg(path);
    const QString part = path + QStringLiteral(".%1.part").arg(QCoreApplication::applicationPid());
    const QSize size = frames.front().size();
    QProcess encoder;
    encoder.setProcessChannelMode(QProcess::SeparateChannels);
    encoder.start(ffmpeg,
                  {"-hide_banner", "-loglevel",
                   "error",        "-y",
                   "-f",           "rawvideo",
                   "-pix_fmt",     "rgb24",
                   "-s",           QStringLiteral("%1x%2").arg(size.width()).arg(size.height()),
                   "-r",           QString::number(fps),
                   "-i",           "-",
                   "-vf",          "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                   "-c:v",         "libx264",
                   "-crf", // near-lossless: a movie for a tumour board, not for the web
                   "12",           "-pix_fmt",
                   "yuv420p",      "-movflags",
                   "+faststart",   "-f",
                   "mp4",          part});
    if (!encoder.waitForStarted(30000))
        return QStringLiteral("cannot write %1: ffmpeg did not start (%2)")
            .arg(path, encoder.errorString());
    const std::vector<uint8_t> pixels = tightRgb(frames);
    const char* data = reinterpret_cast<const char*>(pixels.data());
    for (qint64 at = 0, total = qint64(pixels.size()); at < total;) {
        const qint64 n = encoder.write(data + at, std::min<qint64>(total - at, 1 << 20));
        if (n <= 0 || !encoder.waitForBytesWritten(60000))
            break;
        at += n;
    }
    encoder.closeWriteChannel();
    const bool done = encoder.waitForFinished(600000) &&
                      encoder.exitStatus() == QProcess::NormalExit && encoder.exitCode() == 0;
    if (!done) {
        const QString why = QString::fromLocal8Bit(encoder.readAllStandardError()).trimmed();
        QFile::remove(part);
        return QStringLiteral("cannot write %1: ffmpeg failed (%2)")
            .arg(path, why.isEmpty() ? encoder.errorString() : why);
    }
    if (!QFile::exists(part) ||
        ::rename(QFile::encodeName(part).constData(), QFile::encodeName(path).constData()) != 0) {
        QFile::remove(part);
        return QStringLiteral("cannot write %1: %2")
            .arg(path, QString::fromLocal8Bit(std::strerror(errno)));
    }
    return {};
}

} // namespace

QString writeMovie(const std::vector<QImage>& frames, int fps, const QString& path,
                   const Scene& scene, const LoadedVolume& loaded) {
    if (frames.empty())
        return QStringLiteral("a movie needs frames");
    for (const QImage& f : frames)
        if (f.size() != frames.front().size())
            return QStringLiteral("the frames of a movie must be of one size");
    if (isDicomPath(path))
        return captureOf(frames, 1000.0 / std::max(fps, 1), path, scene, loaded, false);
    if (isFolderPath(path))
        return seriesOf(frames, path, scene, loaded);
    if (QFileInfo(path).suffix().compare("mp4", Qt::CaseInsensitive) != 0)
        return QStringLiteral("%1: a movie is written as .mp4, as a DICOM .dcm or into a folder")
            .arg(path);
    return mp4Of(frames, std::clamp(fps, 1, 120), path);
}

QString writeExport(const QImage& image, const QString& path, const Scene& scene,
                    const LoadedVolume& loaded, bool burnedInAnnotation) {
    if (!isDicomPath(path)) // a rendering is opaque: no alpha channel in the file
        return writeImageFile(image.convertToFormat(QImage::Format_RGB888), path);
    return captureOf({image}, 0, path, scene, loaded, burnedInAnnotation);
}

} // namespace fovea
