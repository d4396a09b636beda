#include "ImageFile.h"

#include "AtomicFile.h"

#include <QBuffer>
#include <QFileInfo>
#include <QImageWriter>

namespace fovea {

QString writeImageFile(const QImage& image, const QString& path) {
    const QString suffix = QFileInfo(path).suffix().toLower();
    const QByteArray format = suffix == "tif" || suffix == "tiff"   ? "tiff"
                              : suffix == "jpg" || suffix == "jpeg" ? "jpeg"
                                                                    : "png";
    // Encoded in memory first: the file is written once, whole, or not at all.
    QByteArray bytes;
    QBuffer buffer(&bytes);
    buffer.open(QIODevice::WriteOnly);
    QImageWriter writer(&buffer, format);
    if (!writer.write(image))
        return QStringLiteral("cannot write %1: %2").arg(path, writer.errorString());
    return writeFileAtomically(path, bytes);
}

} // namespace fovea
