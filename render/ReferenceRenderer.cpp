#include "ReferenceRenderer.h"

#include "AtomicFile.h"

#include "Cuts.h"
#include "OpacityCorrection.h"
#include "ParallelRows.h"

#include <QCryptographicHash>
#include <QDir>
#include <QFile>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

namespace fovea {
namespace {

struct Accumulated {
    double r = 0, g = 0, b = 0, transmittance = 1;
    double stopT = -1; // the ray parameter where transmittance fell below the cut-off
};

class ReferenceRay {
  public:
    ReferenceRay(const Volume& v, const MinMaxBlocks& blocks, const std::vector<bool>& clearBlocks,
                 const TransferFunction& tf, double dt, double ratio, double cutoff,
                 std::optional<ShadingFrame> shading, std::vector<CutPlane> cuts)
        : m_v(v), m_blocks(blocks), m_clear(clearBlocks), m_tf(tf), m_dt(dt), m_ratio(ratio),
          m_cutoff(cutoff), m_shading(shading), m_cuts(std::move(cuts)) {}

    Accumulated integrate(const Ray& ray) const {
        Accumulated acc;
        Vec3 o, d;
        double t0 = 0, t1 = 0;
        if (!inside(ray, o, d, t0, t1))
            return acc;
        for (int64_t k = int64_t(std::ceil(t0 / m_dt)); double(k) * m_dt <= t1; ++k) {
            const double t = double(k) * m_dt;
            sample(o + t * d, acc);
            if (acc.transmittance < m_cutoff) {
                acc.stopT = t;
                break;
            }
        }
        return acc;
    }

    // A projection: the maximum, minimum or mean of the trilinear field
    // over the ray's inside, from the fine samples and the two face points
    // (the mean by the trapezoid rule over them), through the exact TF.
    Accumulated project(const Ray& ray, Blend blend) const {
        Accumulated acc;
        Vec3 o, d;
        double t0 = 0, t1 = 0;
        if (!inside(ray, o, d, t0, t1))
            return acc;
        double best = valueAt(o + t0 * d), area = 0, lastT = t0, lastValue = best;
        auto take = [&](double t) {
            const double v = valueAt(o + t * d);
            best = blend == Blend::Mip ? std::max(best, v) : std::min(best, v);
            area += 0.5 * (v + lastValue) * (t - lastT);
            lastT = t;
            lastValue = v;
        };
        for (int64_t k = int64_t(std::floor(t0 / m_dt)) + 1; double(k) * m_dt < t1; ++k)
            take(double(k) * m_dt);
        take(t1);
        const double value = blend != Blend::Average ? best : (t1 > t0 ? area / (t1 - t0) : lastValue);
        const double hu = m_v.valueMap.toValue(value);
        const double alpha = m_tf.opacityAt(hu);
        const Rgb col = m_tf.colorAt(hu);
        acc.r = alpha * col.r;
        acc.g = alpha * col.g;
        acc.b = alpha * col.b;
        acc.transmittance = 1 - alpha;
        return acc;
    }

  private:
    // The ray in index space and where it enters and leaves the box
    // [0, n - 1]^3; false when it misses.
    bool inside(const Ray& ray, Vec3& o, Vec3& d, double& t0, double& t1) const {
        o = m_v.worldToIndex(ray.origin);
        const Vec3 dl = m_v.direction.transposed() * ray.direction;
        d = {dl.x / m_v.spacing.x, dl.y / m_v.spacing.y, dl.z / m_v.spacing.z};
        t0 = 0;
        t1 = std::numeric_limits<double>::infinity();
        const Dims n = m_v.dims();
        for (int a = 0; a < 3; ++a) {
            const double hi = double(n[a] - 1);
            if (d[a] == 0) {
                if (o[a] < 0 || o[a] > hi)
                    return false;
                continue;
            }
            const double ta = -o[a] / d[a], tb = (hi - o[a]) / d[a];
            t0 = std::max(t0, std::min(ta, tb));
            t1 = std::min(t1, std::max(ta, tb));
        }
        // The cuts, in patient space: dot(n, origin + t dir - o) >= 0.
        for (const CutPlane& cut : m_cuts) {
            const double at0 = dot(cut.normal, ray.origin - cut.origin), slope = dot(cut.normal, ray.direction);
            if (slope == 0) {
                if (at0 < 0)
                    return false;
            } else if (slope > 0) {
                t0 = std::max(t0, -at0 / slope);
            } else {
                t1 = std::min(t1, -at0 / slope);
            }
        }
        return t1 >= t0;
    }

    // The trilinear interpolant at p, clamped into the volume; its cell in *cell.
    double valueAt(Vec3 p, int64_t* cell = nullptr) const {
        const Dims n = m_v.dims();
        int64_t c[3];
        double f[3];
        for (int a = 0; a < 3; ++a) {
            const double x = std::clamp(p[a], 0.0, double(n[a] - 1));
            c[a] = std::min(int64_t(std::floor(x)), std::max<int64_t>(n[a] - 2, 0));
            f[a] = x - double(c[a]);
        }
        if (cell)
            std::copy(c, c + 3, cell);
        double value = 0;
        for (int corner = 0; corner < 8; ++corner) {
            const int64_t i = std::min(c[0] + (corner & 1), n.x - 1);
            const int64_t j = std::min(c[1] + ((corner >> 1) & 1), n.y - 1);
            const int64_t k = std::min(c[2] + ((corner >> 2) & 1), n.z - 1);
            const double w = ((corner & 1) ? f[0] : 1 - f[0]) * (((corner >> 1) & 1) ? f[1] : 1 - f[1]) *
                             (((corner >> 2) & 1) ? f[2] : 1 - f[2]);
            value += w * double(m_v.at(i, j, k));
        }
        return value;
    }

    // The difference of the trilinear field one voxel either side, the far
    // point clamped into the volume (one-sided at the faces).
    Vec3 gradientAt(Vec3 p) const {
        const Dims n = m_v.dims();
        Vec3 g;
        for (int a = 0; a < 3; ++a) {
            const double x = std::clamp(p[a], 0.0, double(n[a] - 1));
            Vec3 hi = p, lo = p;
            hi[a] = std::min(x + 1.0, double(n[a] - 1));
            lo[a] = std::max(x - 1.0, 0.0);
            g[a] = hi[a] > lo[a] ? (valueAt(hi) - valueAt(lo)) / (hi[a] - lo[a]) : 0.0;
        }
        return g;
    }

    void sample(Vec3 p, Accumulated& acc) const {
        int64_t c[3];
        const double value = valueAt(p, c);
        const int64_t block = m_blocks.blockIndex(c[0] >> MinMaxBlocks::BlockShift,
                                                  c[1] >> MinMaxBlocks::BlockShift,
                                                  c[2] >> MinMaxBlocks::BlockShift);
        if (m_clear[size_t(block)])
            return;
        const double hu = m_v.valueMap.toValue(value);
        const double alphaTf = correctedOpacity(m_tf.opacityAt(hu), m_ratio);
        if (alphaTf <= 0)
            return;
        Rgb col = m_tf.colorAt(hu);
        double alpha = alphaTf;
        if (m_shading) {
            const ShadeFactors shade = shadeFromGradient(*m_shading, gradientAt(p));
            alpha *= shade.opacityFactor;
            if (alpha <= 0)
                return;
            col = {std::min(col.r * shade.diffuseFactor + shade.specular, 1.0),
                   std::min(col.g * shade.diffuseFactor + shade.specular, 1.0),
                   std::min(col.b * shade.diffuseFactor + shade.specular, 1.0)};
        }
        const double w = acc.transmittance * alpha;
        acc.r += w * col.r;
        acc.g += w * col.g;
        acc.b += w * col.b;
        acc.transmittance *= 1 - alpha;
    }

    const Volume& m_v;
    const MinMaxBlocks& m_blocks;
    const std::vector<bool>& m_clear;
    const TransferFunction& m_tf;
    double m_dt, m_ratio, m_cutoff;
    std::optional<ShadingFrame> m_shading;
    std::vector<CutPlane> m_cuts; // patient space
};

// Largest TF opacity over [lo, hi]: a piecewise-linear function peaks at an
// end of the range or at one of its points inside it.
double maxOpacityOver(const TransferFunction& tf, double lo, double hi) {
    double m = std::max(tf.opacityAt(lo), tf.opacityAt(hi));
    for (const auto& p : tf.opacityPoints())
        if (p.value > lo && p.value < hi)
            m = std::max(m, p.opacity);
    return m;
}

double psnrOf(double sumSq, int64_t count) {
    if (count == 0 || sumSq == 0)
        return std::numeric_limits<double>::infinity();
    return 10.0 * std::log10(255.0 * 255.0 / (sumSq / double(count)));
}

std::vector<bool> clearBlocks(const Volume& volume, const MinMaxBlocks& blocks, const TransferFunction& tf) {
    std::vector<bool> clear(size_t(blocks.blockCount()));
    for (int64_t b = 0; b < blocks.blockCount(); ++b)
        clear[size_t(b)] = maxOpacityOver(tf, volume.valueMap.toValue(blocks.minAt(b)),
                                          volume.valueMap.toValue(blocks.maxAt(b))) <= 0;
    return clear;
}

double referenceStep(const RayCastSettings& settings, const ReferenceSettings& reference) {
    return settings.sampleDistance / std::max(settings.stepFactor, 1) / reference.stepDivisor;
}

std::optional<ShadingFrame> referenceShading(const Volume& volume, const MinMaxBlocks& blocks, const Camera& camera,
                                             const RayCastSettings& settings) {
    if (!settings.shading.needsGradient())
        return std::nullopt;
    return shadingFrame(settings.shading, camera, volume, double(blocks.storedMax()) - double(blocks.storedMin()));
}

} // namespace

std::optional<double> referencePick(const Volume& volume, const MinMaxBlocks& blocks, const Camera& camera,
                                    int width, int height, double px, double py, const TransferFunction& tf,
                                    const RayCastSettings& settings, const ReferenceSettings& reference,
                                    double opacity) {
    const std::vector<bool> clear = clearBlocks(volume, blocks, tf);
    const double dt = referenceStep(settings, reference);
    const ReferenceRay integrator(volume, blocks, clear, tf, dt, dt / settings.opacityUnitDistance, 1.0 - opacity,
                                  referenceShading(volume, blocks, camera, settings), settings.cuts.planes());
    const Accumulated a = integrator.integrate(ViewRays(camera, width, height).through(px, py));
    if (a.stopT < 0)
        return std::nullopt;
    return a.stopT;
}

FloatImage renderReference(const Volume& volume, const MinMaxBlocks& blocks, const Camera& camera,
                           int width, int height, const TransferFunction& tf,
                           const RayCastSettings& settings, const ReferenceSettings& reference,
                           const std::atomic<bool>* cancel) {
    FloatImage out{width, height, std::vector<float>(size_t(int64_t(width) * height * 3), 0.0f)};
    const std::vector<bool> clear = clearBlocks(volume, blocks, tf);
    const double dt = referenceStep(settings, reference);
    const ReferenceRay integrator(volume, blocks, clear, tf, dt, dt / settings.opacityUnitDistance,
                                  reference.transmittanceCutoff, referenceShading(volume, blocks, camera, settings),
                                  settings.cuts.planes());
    const ViewRays rays(camera, width, height);
    const int grid = std::max(1, int(std::lround(std::sqrt(double(reference.raysPerPixel)))));
    const Rgb bg = settings.background;
    runInterleavedRows(
        height, reference.threads,
        [&](int y) {
            for (int x = 0; x < width; ++x) {
                double r = 0, g = 0, b = 0;
                for (int sy = 0; sy < grid; ++sy)
                    for (int sx = 0; sx < grid; ++sx) {
                        const Ray ray = rays.through(x + (sx + 0.5) / grid, y + (sy + 0.5) / grid);
                        const Accumulated a = isProjection(settings.blend) ? integrator.project(ray, settings.blend)
                                                                           : integrator.integrate(ray);
                        r += a.r + a.transmittance * bg.r;
                        g += a.g + a.transmittance * bg.g;
                        b += a.b + a.transmittance * bg.b;
                    }
                float* px = &out.rgb[size_t((int64_t(y) * width + x) * 3)];
                const double inv = 1.0 / double(grid * grid);
                px[0] = float(r * inv);
                px[1] = float(g * inv);
                px[2] = float(b * inv);
            }
        },
        cancel);
    return out;
}

FloatImage cachedReference(const QString& dir, const QByteArray& sceneKey, const Volume& volume,
                           const MinMaxBlocks& blocks, const Camera& camera, int width, int height,
                           const TransferFunction& tf, const RayCastSettings& settings,
                           const ReferenceSettings& reference) {
    QCryptographicHash hash(QCryptographicHash::Sha256);
    hash.addData(sceneKey);
    const double numbers[] = {camera.position.x, camera.position.y, camera.position.z,
                              camera.focalPoint.x, camera.focalPoint.y, camera.focalPoint.z,
                              camera.viewUp.x, camera.viewUp.y, camera.viewUp.z, camera.viewAngle,
                              camera.parallel ? 1.0 : 0.0, camera.parallelScale, double(width),
                              double(height), settings.sampleDistance, double(settings.stepFactor),
                              settings.opacityUnitDistance, settings.background.r,
                              settings.background.g, settings.background.b,
                              double(reference.stepDivisor), double(reference.raysPerPixel),
                              reference.transmittanceCutoff, double(volume.voxelCount())};
    hash.addData(QByteArrayView(reinterpret_cast<const char*>(numbers), sizeof numbers));
    if (isProjection(settings.blend)) // composite keys stay as they were
        hash.addData(QByteArray("blend:") + blendName(settings.blend));
    for (const CutPlane& cut : settings.cuts.planes()) { // uncut keys stay as they were
        const double plane[] = {cut.origin.x, cut.origin.y, cut.origin.z, cut.normal.x, cut.normal.y, cut.normal.z};
        hash.addData(QByteArrayView(reinterpret_cast<const char*>(plane), sizeof plane));
    }
    if (settings.shading.needsGradient() && !isProjection(settings.blend)) { // unshaded keys stay as they were, and so do their cached images
        const Shading& sh = settings.shading;
        const double shading[] = {sh.enabled ? 1.0 : 0.0, sh.ambient, sh.diffuse, sh.specular, sh.specularPower};
        hash.addData(QByteArrayView(reinterpret_cast<const char*>(shading), sizeof shading));
        for (const auto& [magnitude, factor] : sh.gradientOpacity)
            hash.addData(QByteArray::number(magnitude, 'g', 17) + ":" + QByteArray::number(factor, 'g', 17) + ";");
    }
    for (const auto& p : tf.opacityPoints())
        hash.addData(QByteArray::number(p.value, 'g', 17) + ":" + QByteArray::number(p.opacity, 'g', 17) + ";");
    for (const auto& p : tf.colorPoints())
        hash.addData(QByteArray::number(p.value, 'g', 17) + ":" + QByteArray::number(p.color.r, 'g', 17) +
                     "," + QByteArray::number(p.color.g, 'g', 17) + "," +
                     QByteArray::number(p.color.b, 'g', 17) + ";");
    const QString file = QDir(dir).filePath(QString::fromLatin1(hash.result().toHex()) + ".ref");
    const int64_t bytes = int64_t(width) * height * 3 * int64_t(sizeof(float));

    QFile cached(file);
    if (cached.open(QIODevice::ReadOnly) && cached.size() == bytes) {
        FloatImage img{width, height, std::vector<float>(size_t(int64_t(width) * height * 3))};
        if (cached.read(reinterpret_cast<char*>(img.rgb.data()), bytes) == bytes)
            return img;
    }
    FloatImage img = renderReference(volume, blocks, camera, width, height, tf, settings, reference);
    QDir().mkpath(dir);
    // A cache: a failed write costs the next run a render, nothing else.
    writeFileAtomically(file, QByteArray::fromRawData(reinterpret_cast<const char*>(img.rgb.data()), qsizetype(bytes)));
    return img;
}

namespace {

// PSNR, max and RMS error over a region, from a per-channel difference.
template <typename Diff> ImageError compareRegion(PixelRect region, Diff diffAt) {
    ImageError e;
    double sumSq = 0;
    int64_t count = 0;
    for (int y = region.y; y < region.y + region.height; ++y)
        for (int x = region.x; x < region.x + region.width; ++x)
            for (int c = 0; c < 3; ++c) {
                const double diff = diffAt(x, y, c);
                sumSq += diff * diff;
                e.maxError = std::max(e.maxError, std::abs(diff));
                ++count;
            }
    e.psnr = psnrOf(sumSq, count);
    e.rmse = count ? std::sqrt(sumSq / double(count)) : 0;
    return e;
}

} // namespace

ImageError compareToReference(const uint8_t* rgba, int64_t strideBytes, const FloatImage& reference,
                              PixelRect region) {
    return compareRegion(region, [&](int x, int y, int c) {
        return double(rgba[y * strideBytes + x * 4 + c]) -
               255.0 * double(std::clamp(reference.at(x, y, c), 0.0f, 1.0f));
    });
}

ImageError compareImages(const uint8_t* a, int64_t strideA, const uint8_t* b, int64_t strideB,
                         PixelRect region) {
    return compareRegion(region, [&](int x, int y, int c) {
        return double(a[y * strideA + x * 4 + c]) - double(b[y * strideB + x * 4 + c]);
    });
}

} // namespace fovea
