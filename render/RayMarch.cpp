#include "RayMarch.h"

#include "Camera.h"
#include "EmptySpaceMap.h"
#include "MinMaxBlocks.h"
#include "Shading.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fovea {

std::vector<ClassifiedPair> pairTable(const std::vector<ClassifiedSample>& e) {
    std::vector<ClassifiedPair> pairs(e.size() > 1 ? e.size() - 1 : 0);
    for (size_t i = 0; i < pairs.size(); ++i)
        pairs[i] = {e[i].opacity, e[i + 1].opacity, e[i].r, e[i + 1].r,
                    e[i].g,       e[i + 1].g,       e[i].b, e[i + 1].b};
    return pairs;
}

MarchContext marchGeometry(const VolumeGeometry& geometry, const VoxelWindow& window) {
    MarchContext c{};
    c.voxels = window.data;
    const Dims d = geometry.dims;
    for (int a = 0; a < 3; ++a) {
        c.n[a] = d[a];
        c.cellMax[a] = std::max<int64_t>(d[a] - 2, 0);
        c.upper[a] = float(d[a] - 1);
        c.windowLo[a] = window.box.lo[a];
    }
    const int64_t wx = window.box.extent(0), wy = window.box.extent(1);
    c.stride[0] = d.x > 1 ? 1 : 0;
    c.stride[1] = d.y > 1 ? wx : 0;
    c.stride[2] = d.z > 1 ? wx * wy : 0;
    c.windowVoxels = window.box.voxelCount();
    return c;
}

IndexTransform::IndexTransform(const VolumeGeometry& volume) : origin(volume.origin), dims(volume.dims) {
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            m[r][c] = volume.direction.m[c][r] / volume.spacing[r];
}

IndexRay toIndexRay(const IndexTransform& x, const Ray& ray, double dt) {
    const Vec3 rel = ray.origin - x.origin;
    double o[3], d[3];
    for (int r = 0; r < 3; ++r) {
        o[r] = x.m[r][0] * rel.x + x.m[r][1] * rel.y + x.m[r][2] * rel.z;
        d[r] = x.m[r][0] * ray.direction.x + x.m[r][1] * ray.direction.y + x.m[r][2] * ray.direction.z;
    }
    double tEnter = 0.0, tExit = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        const double hi = double(x.dims[a] - 1);
        if (d[a] == 0.0) {
            if (o[a] < 0.0 || o[a] > hi)
                tExit = -1.0;
            continue;
        }
        const double inv = 1.0 / d[a];
        double t0 = (0.0 - o[a]) * inv, t1 = (hi - o[a]) * inv;
        if (t0 > t1)
            std::swap(t0, t1);
        tEnter = std::max(tEnter, t0);
        tExit = std::min(tExit, t1);
    }
    IndexRay r{};
    for (int a = 0; a < 3; ++a) {
        r.o[a] = float(o[a]);
        r.d[a] = float(d[a]);
    }
    if (!(tExit >= tEnter)) {
        r.kBegin = 1;
        r.kEnd = 0;
        return r;
    }
    // A product, not a quotient: a sample a rounding error outside the box is
    // clamped onto its face, so either is safe, and this is faster.
    const double perStep = 1.0 / dt;
    r.kBegin = int64_t(std::ceil(tEnter * perStep));
    r.kEnd = int64_t(std::floor(tExit * perStep));
    setFaceLengths(r, tEnter * perStep, tExit * perStep, dt);
    return r;
}

void setFaceLengths(IndexRay& ray, double enterSteps, double exitSteps, double dt) {
    if (ray.kEnd <= ray.kBegin)
        return;
    const double enterGap = double(ray.kBegin) - enterSteps, exitGap = exitSteps - double(ray.kEnd);
    ray.firstLength = float(0.5 + 0.5 * enterGap);
    ray.lastLength = float(0.5 + 0.5 * exitGap);
    ray.enterLength = float(0.5 * enterGap);
    ray.exitLength = float(0.5 * exitGap);
    ray.enterT = float(enterSteps * dt);
    ray.exitT = float(exitSteps * dt);
}

float segmentOpacity(float alpha, float length) { return 1.0f - std::pow(1.0f - alpha, length); }

int64_t skipEmptyBox(const MarchContext& c, const IndexRay& ray, const int64_t cell[3], int dist,
                     int64_t k) {
    // The clear cube runs from the block `dist` blocks forward along each axis
    // the ray moves on (and contains it on an axis it does not move along).
    constexpr float Margin = 0.01f; // cells; covers rounding of the sample positions
    float tExit = std::numeric_limits<float>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (ray.d[a] == 0.0f)
            continue;
        const int64_t block = cell[a] >> MinMaxBlocks::BlockShift;
        const float lo = float((block - dist + 1) * MinMaxBlocks::BlockCells) + Margin;
        const float hi = float((block + dist) * MinMaxBlocks::BlockCells) - Margin;
        const float bound = ray.d[a] > 0 ? hi : lo;
        tExit = std::min(tExit, (bound - ray.o[a]) * (1.0f / ray.d[a]));
    }
    const float kExit = std::floor(tExit / c.dt);
    return std::max(k + 1, kExit >= float(ray.kEnd) ? ray.kEnd + 1 : int64_t(kExit) + 1);
}

namespace {

struct SamplePoint {
    int64_t cell[3];
    float f[3];
};

SamplePoint samplePoint(const MarchContext& c, const IndexRay& ray, float t) {
    SamplePoint s;
    for (int a = 0; a < 3; ++a) {
        const float p = std::clamp(ray.o[a] + t * ray.d[a], 0.0f, c.upper[a]);
        s.cell[a] = std::min(int64_t(p), c.cellMax[a]);
        s.f[a] = p - float(s.cell[a]);
    }
    return s;
}

int64_t blockOf(const MarchContext& c, const int64_t cell[3]) {
    return (cell[0] >> MinMaxBlocks::BlockShift) +
           c.blockDims[0] * ((cell[1] >> MinMaxBlocks::BlockShift) +
                             c.blockDims[1] * (cell[2] >> MinMaxBlocks::BlockShift));
}

// The trilinear value in `cell` at fractions `f`, in the packet kernel's order.
float trilinear(const MarchContext& c, const int64_t cell[3], const float f[3]) {
    const int16_t* v = c.voxels + windowIndex(c, cell[0], cell[1], cell[2]);
    const int64_t sx = c.stride[0], sy = c.stride[1], sz = c.stride[2];
    const float c00 = float(v[0]) + f[0] * float(v[sx] - v[0]);
    const float c10 = float(v[sy]) + f[0] * float(v[sy + sx] - v[sy]);
    const float c01 = float(v[sz]) + f[0] * float(v[sz + sx] - v[sz]);
    const float c11 = float(v[sz + sy]) + f[0] * float(v[sz + sy + sx] - v[sz + sy]);
    const float c0 = c00 + f[1] * (c10 - c00);
    const float c1 = c01 + f[1] * (c11 - c01);
    return c0 + f[2] * (c1 - c0);
}

// Classifies `value`, at `s`, for `length` steps and composites it; true
// when the ray has become opaque.
bool composite(const MarchContext& c, const SamplePoint& s, float value, float length, Rgba& acc) {
    const float u = std::max(value - c.storedMin, 0.0f);
    const int i = std::min(int(u), c.tableLast - 1);
    const float w = u - float(i);
    const ClassifiedPair& e = c.table[i];
    float alpha = e.a0 + w * (e.a1 - e.a0);
    if (length != 1.0f)
        alpha = segmentOpacity(alpha, length);
    if (alpha > 0.0f) {
        float r = e.r0 + w * (e.r1 - e.r0), g = e.g0 + w * (e.g1 - e.g0), b = e.b0 + w * (e.b1 - e.b0);
        if (c.shading) {
            const SampleShade shade = shadeSample(c, s.cell, s.f);
            r = std::min(r * shade.diffuseFactor + shade.specular, 1.0f);
            g = std::min(g * shade.diffuseFactor + shade.specular, 1.0f);
            b = std::min(b * shade.diffuseFactor + shade.specular, 1.0f);
            alpha *= shade.opacityFactor;
            if (!(alpha > 0.0f))
                return false;
        }
        const float weight = (1.0f - acc.a) * alpha;
        acc.r += weight * r;
        acc.g += weight * g;
        acc.b += weight * b;
        acc.a += weight;
        return acc.a >= c.opaque;
    }
    return false;
}

// Whether the cell has a voxel below it and two above along axis a.
bool insideAlong(const MarchContext& c, const int64_t cell[3], int a) {
    return cell[a] >= 1 && cell[a] + 2 <= c.n[a] - 1;
}

// Where the cell has a voxel on either side along axis a, the difference of
// the trilinear field one voxel either side along a is the trilinear
// interpolation of the central differences at the cell's eight voxels:
// computed that way, the cell's own voxels (read for the sample's value) and
// the eight beyond them along a suffice.
float cellComponent(const MarchContext& c, const int64_t cell[3], const float f[3], int a) {
    float q[8]; // corners in x-fastest order
    for (int k = 0; k < 8; ++k) {
        int64_t hi[3] = {cell[0] + (k & 1), cell[1] + ((k >> 1) & 1), cell[2] + (k >> 2)};
        int64_t lo[3] = {hi[0], hi[1], hi[2]};
        ++hi[a];
        --lo[a];
        q[k] = float(int(c.voxels[windowIndex(c, hi[0], hi[1], hi[2])]) -
                     int(c.voxels[windowIndex(c, lo[0], lo[1], lo[2])])) *
               0.5f;
    }
    const float c00 = q[0] + f[0] * (q[1] - q[0]), c10 = q[2] + f[0] * (q[3] - q[2]);
    const float c01 = q[4] + f[0] * (q[5] - q[4]), c11 = q[6] + f[0] * (q[7] - q[6]);
    const float c0 = c00 + f[1] * (c10 - c00), c1 = c01 + f[1] * (c11 - c01);
    return c0 + f[2] * (c1 - c0);
}

} // namespace

MarchShading marchShading(const ShadingFrame& f) {
    MarchShading m{};
    m.lit = f.lit;
    m.opacityByGradient = !f.gradientOpacity.empty();
    if (m.opacityByGradient) {
        // In stored units per mm, the kernel's magnitude: TF units / valueScale.
        const double top = f.gradientOpacity.back().first / f.valueScale;
        const double span = top > 0 ? top : 1.0;
        m.opacityScale = float(MarchShading::OpacitySteps / span);
        for (int i = 0; i <= MarchShading::OpacitySteps; ++i)
            m.opacity[size_t(i)] = float(gradientOpacityAt(
                f.gradientOpacity, span * double(i) / MarchShading::OpacitySteps * f.valueScale));
    }
    m.ambient = float(f.ambient);
    m.diffuse = float(f.diffuse);
    m.specular = float(f.specular);
    for (int a = 0; a < 3; ++a) {
        m.light[a] = float(f.light[a]);
        m.inverseSpacing[a] = float(f.inverseSpacing[a]);
    }
    m.inverseFlat = float(f.inverseFlat);
    m.wholePower = f.specularPower >= 1 && f.specularPower <= 128 && f.specularPower == std::floor(f.specularPower)
                       ? int(f.specularPower)
                       : 0;
    if (!m.wholePower)
        for (int i = 0; i <= MarchShading::PowerSteps; ++i)
            m.power[size_t(i)] = float(std::pow(double(i) / MarchShading::PowerSteps, f.specularPower));
    return m;
}

namespace {

// The trilinear value at index position q (inside the volume).
float valueAt(const MarchContext& c, const float q[3]) {
    int64_t cell[3];
    float f[3];
    for (int a = 0; a < 3; ++a) {
        cell[a] = std::min(int64_t(q[a]), c.cellMax[a]);
        f[a] = q[a] - float(cell[a]);
    }
    return trilinear(c, cell, f);
}

// Next to a face along axis a: the difference of the trilinear field one
// voxel either side along a, the far point clamped into the volume and the
// difference divided by the distance spanned (one-sided), as the GL pass and
// the reference take it.
float fieldComponent(const MarchContext& c, const int64_t cell[3], const float f[3], int a) {
    const float p[3] = {float(cell[0]) + f[0], float(cell[1]) + f[1], float(cell[2]) + f[2]};
    float hi[3] = {p[0], p[1], p[2]}, lo[3] = {p[0], p[1], p[2]};
    hi[a] = std::min(p[a] + 1.0f, c.upper[a]);
    lo[a] = std::max(p[a] - 1.0f, 0.0f);
    const float span = hi[a] - lo[a];
    return span > 0.0f ? (valueAt(c, hi) - valueAt(c, lo)) / span : 0.0f;
}

// cosine^power: by squaring for a whole power, else from the table, read
// with linear interpolation.
float specularHighlight(const MarchShading& m, float cosine) {
    if (m.wholePower)
        return raiseWhole(cosine, m.wholePower);
    const float u = cosine * float(MarchShading::PowerSteps);
    const int i = std::min(int(u), MarchShading::PowerSteps - 1);
    const float* power = m.power.data();
    return power[i] + (u - float(i)) * (power[i + 1] - power[i]);
}

} // namespace

void shadingGradient(const MarchContext& c, const int64_t cell[3], const float f[3], float g[3]) {
    for (int a = 0; a < 3; ++a)
        g[a] = insideAlong(c, cell, a) ? cellComponent(c, cell, f, a) : fieldComponent(c, cell, f, a);
}

SampleShade shadeSample(const MarchContext& c, const int64_t cell[3], const float f[3]) {
    const MarchShading& m = *c.shading;
    float g[3];
    shadingGradient(c, cell, f, g);
    for (int a = 0; a < 3; ++a)
        g[a] *= m.inverseSpacing[a];
    const float magnitude = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    const float ramp = std::min(magnitude * m.inverseFlat, 1.0f);
    const float lit = std::abs(g[0] * m.light[0] + g[1] * m.light[1] + g[2] * m.light[2]);
    const float cosine = magnitude > 0.0f ? std::min(lit / magnitude, 1.0f) : 0.0f;
    const float highlight = specularHighlight(m, cosine);
    SampleShade shade{1.0f, 0.0f, 1.0f};
    if (m.lit) {
        shade.diffuseFactor = m.ambient + m.diffuse * (ramp * cosine + (1.0f - ramp));
        shade.specular = m.specular * ramp * highlight;
    }
    if (m.opacityByGradient) {
        const float* table = m.opacity.data();
        const float v = std::min(magnitude * m.opacityScale, float(MarchShading::OpacitySteps));
        const int j = std::min(int(v), MarchShading::OpacitySteps - 1);
        shade.opacityFactor = table[j] + (v - float(j)) * (table[j + 1] - table[j]);
    }
    return shade;
}

bool stepsStayAdjacent(const MarchContext& c, const IndexRay& ray) {
    const float step = float(MinMaxBlocks::BlockCells);
    return std::abs(ray.d[0]) * c.dt <= step && std::abs(ray.d[1]) * c.dt <= step && std::abs(ray.d[2]) * c.dt <= step;
}

float segmentLength(const IndexRay& ray, int64_t k) {
    if (k == ray.kBegin && ray.enterLength > 0.0f)
        return 2.0f * ray.enterLength;
    if (k > ray.kEnd)
        return 2.0f * ray.exitLength;
    return 1.0f;
}

// The range of stored values in the block of `cell`.
void blockRange(const MarchContext& c, const int64_t cell[3], float& lo, float& hi) {
    const int32_t range = c.blockRanges[blockOf(c, cell)];
    lo = float(int16_t(range & 0xffff));
    hi = float(range >> 16);
}

namespace {

// The sub-segment front -> back of `length` sub-steps, ending at sample
// point `s`, shaded with its gradient: opacity and premultiplied colour.
ClassifiedSample shadedSegment(const MarchContext& c, const SamplePoint& s, float front, float back, float length) {
    ClassifiedSample e = readSegment(c.segments, c.segmentPoints, c.segmentInverseBin, c.storedMin, front, back);
    if (length != 1.0f) {
        const float a = segmentOpacity(e.opacity, length);
        const float scale = e.opacity > 0.0f ? a / e.opacity : 0.0f;
        e = {a, e.r * scale, e.g * scale, e.b * scale};
    }
    if (c.shading && e.opacity > 0.0f) {
        const SampleShade shade = shadeSample(c, s.cell, s.f);
        e.r = std::min(e.r * shade.diffuseFactor + shade.specular * e.opacity, e.opacity) * shade.opacityFactor;
        e.g = std::min(e.g * shade.diffuseFactor + shade.specular * e.opacity, e.opacity) * shade.opacityFactor;
        e.b = std::min(e.b * shade.diffuseFactor + shade.specular * e.opacity, e.opacity) * shade.opacityFactor;
        e.opacity *= shade.opacityFactor;
    }
    return e;
}

// Composites a segment's opacity and premultiplied colour behind `acc`;
// true when the ray has become opaque.
bool accumulate(const MarchContext& c, const ClassifiedSample& e, Rgba& acc) {
    if (!(e.opacity > 0.0f))
        return false;
    const float rest = 1.0f - acc.a;
    acc.r += rest * e.r;
    acc.g += rest * e.g;
    acc.b += rest * e.b;
    acc.a += rest * e.opacity;
    return acc.a >= c.opaque;
}

} // namespace

ClassifiedSample refinedSegment(const MarchContext& c, const IndexRay& ray, int64_t k, float front, float back,
                                float length, int64_t& samples) {
    constexpr int Steps = PreintegrationTable::RefineSteps;
    const float t0 = sampleT(ray, k - 1, c.dt), t1 = sampleT(ray, k, c.dt), span = t1 - t0;
    Rgba parts;
    float from = front;
    for (int j = 1; j <= Steps; ++j) {
        const SamplePoint p = samplePoint(c, ray, j < Steps ? t0 + span * (float(j) * (1.0f / Steps)) : t1);
        const float to = j < Steps ? trilinear(c, p.cell, p.f) : back;
        samples += j < Steps ? 1 : 0;
        if (accumulate(c, shadedSegment(c, p, from, to, length), parts))
            break;
        from = to;
    }
    return {parts.a, parts.r, parts.g, parts.b};
}

namespace {

// A sample post-classified for one step: its opacity (unshaded), shaded
// colour and gradient-opacity factor, composited once its neighbouring
// segments are known to be refined or not.
struct PendingSample {
    float a = 0, r = 0, g = 0, b = 0, opacityFactor = 1;
};

PendingSample classifySample(const MarchContext& c, const SamplePoint& s, float value) {
    const float u = std::max(value - c.storedMin, 0.0f);
    const int i = std::min(int(u), c.tableLast - 1);
    const float w = u - float(i);
    const ClassifiedPair& e = c.table[i];
    PendingSample h{e.a0 + w * (e.a1 - e.a0), e.r0 + w * (e.r1 - e.r0), e.g0 + w * (e.g1 - e.g0),
                    e.b0 + w * (e.b1 - e.b0), 1.0f};
    if (c.shading && h.a > 0.0f) {
        const SampleShade shade = shadeSample(c, s.cell, s.f);
        h.r = std::min(h.r * shade.diffuseFactor + shade.specular, 1.0f);
        h.g = std::min(h.g * shade.diffuseFactor + shade.specular, 1.0f);
        h.b = std::min(h.b * shade.diffuseFactor + shade.specular, 1.0f);
        h.opacityFactor = shade.opacityFactor;
    }
    return h;
}

// Composites `h` for `length` steps; true when the ray has become opaque.
bool compositePart(const MarchContext& c, const PendingSample& h, float length, Rgba& acc) {
    if (!(length > 0.0f))
        return false;
    float alpha = partOpacity(h.a, length);
    if (c.shading)
        alpha *= h.opacityFactor;
    if (!(alpha > 0.0f))
        return false;
    const float weight = (1.0f - acc.a) * alpha;
    acc.r += weight * h.r;
    acc.g += weight * h.g;
    acc.b += weight * h.b;
    acc.a += weight;
    return acc.a >= c.opaque;
}

Rgba marchSegments(const MarchContext& c, const IndexRay& ray, MarchCounters& counters) {
    Rgba acc;
    const int octant = EmptySpaceMap::octantOf(ray.d[0], ray.d[1], ray.d[2]);
    const int64_t first = firstSample(ray), last = lastSample(ray);
    float previous = 0.0f;
    PendingSample pending{}; // sample k - 1, when known
    bool known = false;      // previous and pending hold sample k - 1
    bool owesBack = false;   // pending's half of the segment before it is still to composite
    const bool adjacent = stepsStayAdjacent(c, ray);
    for (int64_t k = first; k <= last;) {
        const SamplePoint s = samplePoint(c, ray, sampleT(ray, k, c.dt));
        const int dist = c.distance ? c.distance[octant * c.blockCount + blockOf(c, s.cell)] : 0;
        // A sample in a clear block is not read unless the segment into it
        // may be refined; one reached by a jump reads the value one sample
        // back only when the segment into it may be (the values it lacks
        // are bounded by their blocks' ranges). Unread samples lie in clear
        // blocks, so they are invisible.
        bool read = dist == 0;
        float value = read ? trilinear(c, s.cell, s.f) : 0.0f;
        counters.samples += read ? 1 : 0;
        bool refine = false;
        // Between two clear blocks nothing shows (stepsStayAdjacent), so
        // only a clear sample after a read one is bounded.
        if (k > first && (read || known || !adjacent)) {
            float lo = previous, hi = previous;
            SamplePoint back{};
            if (!known) {
                back = samplePoint(c, ray, sampleT(ray, k - 1, c.dt));
                blockRange(c, back.cell, lo, hi);
            }
            float backLo = value, backHi = value;
            if (!read)
                blockRange(c, s.cell, backLo, backHi);
            if (refinesSegment(c, std::min(lo, backLo), std::max(hi, backHi))) {
                if (!known) {
                    previous = trilinear(c, back.cell, back.f);
                    ++counters.samples;
                }
                if (!read) {
                    value = trilinear(c, s.cell, s.f);
                    ++counters.samples;
                    read = true;
                }
                refine = refinesSegment(c, previous, value);
            }
        }
        int64_t opaqueAt = -1; // the sample whose composite made the ray opaque
        if (first == last) {
            opaqueAt = read && composite(c, s, value, 1.0f, acc) ? k : -1;
        } else if (k > first) {
            // Sample k - 1: its halves of the segments either side that are not refined.
            const float length = segmentLength(ray, k);
            if (known &&
                compositePart(c, pending,
                              (owesBack ? 0.5f * segmentLength(ray, k - 1) : 0.0f) + (refine ? 0.0f : 0.5f * length),
                              acc))
                opaqueAt = k - 1;
            if (refine && opaqueAt < 0 &&
                accumulate(c, refinedSegment(c, ray, k, previous, value, length, counters.samples), acc))
                opaqueAt = k;
        }
        if (opaqueAt >= 0) {
            counters.stoppedAt = opaqueAt;
            break;
        }
        if (read && first != last)
            pending = classifySample(c, s, value);
        owesBack = k > first && !refine;
        previous = value;
        known = read;
        int64_t next = k + 1;
        if (dist > 0) {
            ++counters.skips;
            next = skipEmptyBox(c, ray, s.cell, dist, k);
            known = known && next == k + 1;
        }
        k = next;
        // The last sample read: its half of the segment before it.
        if (k > last && known && owesBack && compositePart(c, pending, 0.5f * segmentLength(ray, k - 1), acc))
            counters.stoppedAt = k - 1;
    }
    return acc;
}

} // namespace

Rgba marchScalar(const MarchContext& c, const IndexRay& ray, MarchCounters& counters) {
    if (c.segments)
        return marchSegments(c, ray, counters);
    Rgba acc;
    const int octant = EmptySpaceMap::octantOf(ray.d[0], ray.d[1], ray.d[2]);
    const int64_t last = lastSample(ray);
    for (int64_t k = firstSample(ray); k <= last;) {
        const SamplePoint s = samplePoint(c, ray, sampleT(ray, k, c.dt));
        if (c.distance) {
            const int dist = c.distance[octant * c.blockCount + blockOf(c, s.cell)];
            if (dist > 0) {
                ++counters.skips;
                k = skipEmptyBox(c, ray, s.cell, dist, k);
                continue;
            }
        }
        ++counters.samples;
        if (composite(c, s, trilinear(c, s.cell, s.f), sampleLength(ray, k), acc)) {
            counters.stoppedAt = k;
            break;
        }
        ++k;
    }
    return acc;
}

} // namespace fovea
