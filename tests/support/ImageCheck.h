#pragma once

// Image comparison for QtTest suites: PSNR against an expected image, with
// the actual, expected and amplified difference images saved on failure so
// a red test shows what went wrong.

#include "ReferenceRenderer.h"

#include <QDir>
#include <QImage>
#include <QString>
#include <QTest>

#include <algorithm>
#include <cstdlib>

namespace fovea::test {

inline QString failureDir() {
    const QString dir = QDir::temp().filePath("fovea-test-failures");
    QDir().mkpath(dir);
    return dir;
}

inline QImage differenceImage(const QImage& a, const QImage& b) {
    QImage diff(a.size(), QImage::Format_RGB888);
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const QRgb p = a.pixel(x, y), q = b.pixel(x, y);
            auto d = [](int u, int v) { return std::min(255, 8 * std::abs(u - v)); };
            diff.setPixel(x, y, qRgb(d(qRed(p), qRed(q)), d(qGreen(p), qGreen(q)), d(qBlue(p), qBlue(q))));
        }
    return diff;
}

inline double psnr(const QImage& actual, const QImage& expected, PixelRect region = {}) {
    const QImage a = actual.convertToFormat(QImage::Format_RGBA8888);
    const QImage b = expected.convertToFormat(QImage::Format_RGBA8888);
    if (region.area() == 0)
        region = {0, 0, a.width(), a.height()};
    return compareImages(a.constBits(), a.bytesPerLine(), b.constBits(), b.bytesPerLine(), region).psnr;
}

// True when actual matches expected to at least minPsnr dB; otherwise saves
// NAME-actual.png, NAME-expected.png and NAME-diff.png (x8) and says where.
inline bool matches(const QImage& actual, const QImage& expected, double minPsnr, const QString& name,
                    PixelRect region = {}) {
    if (actual.size() != expected.size()) {
        qWarning("%s: sizes differ", qPrintable(name));
        return false;
    }
    const double db = psnr(actual, expected, region);
    if (db >= minPsnr)
        return true;
    const QString base = QDir(failureDir()).filePath(name);
    actual.save(base + "-actual.png");
    expected.save(base + "-expected.png");
    differenceImage(actual.convertToFormat(QImage::Format_RGBA8888),
                    expected.convertToFormat(QImage::Format_RGBA8888))
        .save(base + "-diff.png");
    qWarning("%s: %.2f dB < %.2f dB; images saved as %s-*.png", qPrintable(name), db, minPsnr,
             qPrintable(base));
    return false;
}

} // namespace fovea::test
