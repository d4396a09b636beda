#pragma once

#include <QImage>
#include <QString>

namespace fovea {

// Writes `image` to `path` as its suffix says (PNG unless .tif/.tiff/.jpg),
// atomically (writeFileAtomically), so a full disk or a killed process
// leaves the previous file whole and no partial image under the name. Returns why not, in plain
// words naming the file ("cannot write out.png: No space left on device"),
// empty on success.
QString writeImageFile(const QImage& image, const QString& path);

} // namespace fovea
