#version 330 core
// The context pass of DESIGN.md's optical model, step for step the CPU
// pass's marchScalar (render/RayMarch.cpp): samples at t_k = k * dt from the
// ray origin, trilinear in index space (the texture unit's filter), the shared
// classification table read with linear interpolation, opacity corrected for
// the step on upload, front-to-back compositing, early termination, and the
// same octant distance map for exact empty-space skipping.
//
// The program is built per feature set (GlRayCaster::programFor): the
// FOVEA_* defines below are prepended after #version for the features the
// scene uses, so a frame never pays for code it does not run.
//   FOVEA_PREINTEGRATED     refined pre-integrated classification
//   FOVEA_GRADIENT          the gradient is needed (lit colours or gradient opacity)
//   FOVEA_LIT               the colours are lit
//   FOVEA_GRADIENT_OPACITY  gradient opacity is on
//   FOVEA_PROJECTION b      a projection instead of compositing: b is Blend's
//                           value (1 MIP, 2 MinIP, 3 mean); none of the above
//   FOVEA_CUTS              a crop box or clip planes narrow each ray's interval
//   FOVEA_JITTER            each ray starts a hashed fraction of a step nearer the eye
#ifdef FOVEA_GRADIENT
const bool shading = true;
#else
const bool shading = false;
#endif
#ifdef FOVEA_LIT
const bool lit = true;
#else
const bool lit = false;
#endif
#ifdef FOVEA_GRADIENT_OPACITY
const bool gradientOpacityOn = true;
#else
const bool gradientOpacityOn = false;
#endif

uniform sampler3D volumeTexture;    // stored values / 32767, R16_SNORM, linear
uniform usampler3D distanceTexture; // per block: 8 octant distances, RG32UI
uniform samplerBuffer tableTexture; // per stored value: opacity, r, g, b
uniform int tableLast;
// Projections (render/march/ProjectionMarch.h): the stored value past which
// the (uncorrected) table is flat; the distance map is the projection's.
uniform float projectionStop;
// Pre-integrated classification (render/Preintegration.h): per (front, back)
// grid value pair, the segment's opacity and premultiplied colour.
uniform sampler2D segmentTexture; // sub-segments, texel (back, front), RGBA32F, read with texelFetch
uniform usampler2D refineTexture;       // per flag cell (back bin, front bin): 1 where a segment is refined
uniform int refinePoints;               // the flags' grid
uniform float refineInverseBin;
uniform int refineSteps;                // PreintegrationTable::RefineSteps
uniform int segmentPoints;
uniform float segmentInverseBin;
uniform float storedMin;
uniform ivec3 dims;
uniform vec3 inverseDims;
uniform bool skipping;
#ifdef FOVEA_CUTS
const int MaxCutPlanes = 12;          // Cuts::MaxPlanes
uniform int cutCount;
uniform vec4 cutPlanes[MaxCutPlanes]; // index space: kept where dot(xyz, p) >= w
#endif
uniform float dt;
uniform float opaque;
uniform vec3 background;

// Gradient shading (render/Shading.h): a headlight, two-sided, VTK's terms;
// gradient opacity, piecewise linear over the magnitude in TF units per mm.
const int MaxGradientOpacityPoints = 64;
uniform float ambient, diffuse, specular, specularPower;
uniform int gradientOpacityCount; // 0: off
uniform vec2 gradientOpacityPoints[MaxGradientOpacityPoints]; // (magnitude, factor)
uniform float valueScale;    // |the value map's slope|
uniform vec3 lightIndex;     // the light direction in the volume's axes
uniform vec3 inverseSpacing; // of the context volume
uniform float inverseFlat;   // 1 / the flat threshold

// Ray generation, precomputed in double on the CPU.
uniform bool parallelProjection;
uniform mat3 worldToIndex;
uniform vec3 originIndex;  // camera position, or the top-left pixel corner (parallel), in index space
uniform vec3 forwardWorld; // forward + corner (perspective), forward (parallel)
uniform vec3 xStepWorld, yStepWorld;

out vec4 fragColor;

const int BlockShift = 2;
const int BlockCells = 4;
const float Margin = 0.01;
const float Infinity = 1.0 / 0.0;

struct IndexRay {
    vec3 o, d;
    int kBegin, kEnd;
    // The face samples at enterT and exitT (indices kBegin - 1 and kEnd + 1)
    // and the steps each end sample stands for, as IndexRay in RayMarch.h.
    float firstLength, lastLength, enterT, exitT, enterLength, exitLength;
};

#ifdef FOVEA_JITTER
// RayJitter.h's jitterHash and rayStartJitter, in the same integer steps.
uint jitterHash(uint x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}
float rayStartJitter(uvec2 grid) {
    return float(jitterHash(grid.x ^ jitterHash(grid.y)) >> 8) * (1.0 / 16777216.0);
}
#endif

IndexRay rayThrough(vec2 pixel) {
    IndexRay r;
    vec3 offset = pixel.x * xStepWorld - pixel.y * yStepWorld;
    if (parallelProjection) {
        r.o = originIndex + worldToIndex * offset;
        r.d = worldToIndex * forwardWorld;
    } else {
        r.o = originIndex;
        r.d = worldToIndex * normalize(forwardWorld + offset);
    }
#ifdef FOVEA_JITTER
    // toIndexRay's startSteps: the origin a fraction of a step back along the ray.
    r.o = r.o - (rayStartJitter(uvec2(pixel)) * dt) * r.d;
#endif
    float tEnter = 0.0, tExit = Infinity;
    for (int a = 0; a < 3; ++a) {
        float hi = float(dims[a] - 1);
        if (r.d[a] == 0.0) {
            if (r.o[a] < 0.0 || r.o[a] > hi)
                tExit = -1.0;
            continue;
        }
        float inv = 1.0 / r.d[a];
        float t0 = (0.0 - r.o[a]) * inv, t1 = (hi - r.o[a]) * inv;
        tEnter = max(tEnter, min(t0, t1));
        tExit = min(tExit, max(t0, t1));
    }
#ifdef FOVEA_CUTS
    // Cuts.h's cutInterval.
    for (int p = 0; p < cutCount; ++p) {
        float slope = dot(cutPlanes[p].xyz, r.d), gap = cutPlanes[p].w - dot(cutPlanes[p].xyz, r.o);
        if (slope == 0.0) {
            if (gap > 0.0)
                tExit = -1.0;
        } else if (slope > 0.0) {
            tEnter = max(tEnter, gap / slope);
        } else {
            tExit = min(tExit, gap / slope);
        }
    }
#endif
    if (!(tExit >= tEnter)) {
        r.kBegin = 1;
        r.kEnd = 0;
    } else {
        r.kBegin = int(ceil(tEnter / dt));
        r.kEnd = int(floor(tExit / dt));
    }
    r.firstLength = 1.0;
    r.lastLength = 1.0;
    r.enterT = tEnter;
    r.exitT = tExit;
    r.enterLength = 0.0;
    r.exitLength = 0.0;
    if (r.kEnd > r.kBegin) {
        float enterGap = float(r.kBegin) - tEnter / dt, exitGap = tExit / dt - float(r.kEnd);
        r.firstLength = 0.5 + 0.5 * enterGap;
        r.lastLength = 0.5 + 0.5 * exitGap;
        r.enterLength = 0.5 * enterGap;
        r.exitLength = 0.5 * exitGap;
    }
    return r;
}

int octantOf(vec3 d) {
    return (d.x > 0.0 ? 1 : 0) | (d.y > 0.0 ? 2 : 0) | (d.z > 0.0 ? 4 : 0);
}

int clearDistance(ivec3 cell, int octant) {
    uvec2 words = texelFetch(distanceTexture, cell >> BlockShift, 0).rg;
    uint word = octant < 4 ? words.r : words.g;
    return int((word >> uint(8 * (octant & 3))) & 255u);
}

// First sample index past the clear cube of `dist` blocks at `cell`.
int skipEmptyBox(IndexRay ray, ivec3 cell, int dist, int k) {
    float tExit = Infinity;
    for (int a = 0; a < 3; ++a) {
        if (ray.d[a] == 0.0)
            continue;
        int block = cell[a] >> BlockShift;
        float lo = float((block - dist + 1) * BlockCells) + Margin;
        float hi = float((block + dist) * BlockCells) - Margin;
        float bound = ray.d[a] > 0.0 ? hi : lo;
        tExit = min(tExit, (bound - ray.o[a]) * (1.0 / ray.d[a]));
    }
    float kExit = floor(tExit / dt);
    return max(k + 1, kExit >= float(ray.kEnd) ? ray.kEnd + 1 : int(kExit) + 1);
}

// Trilinear in index space by the texture unit: the texel centres of the
// R16_SNORM texture sit at (i + 0.5) / n, so sample position p maps there.
float trilinear(vec3 p) {
    return texture(volumeTexture, (p + 0.5) * inverseDims).r * 32767.0;
}

float gradientOpacity(float magnitude) {
    if (magnitude <= gradientOpacityPoints[0].x)
        return gradientOpacityPoints[0].y;
    for (int i = 1; i < gradientOpacityCount; ++i) {
        vec2 a = gradientOpacityPoints[i - 1], b = gradientOpacityPoints[i];
        if (magnitude <= b.x)
            return a.y + (magnitude - a.x) / (b.x - a.x) * (b.y - a.y);
    }
    return gradientOpacityPoints[gradientOpacityCount - 1].y;
}

// As the CPU pass's shadeSample, from differences of the filtered field one
// voxel either side (one-sided at the faces), in stored units per mm; a
// flat sample is blended toward facing the light. The colour becomes
// min(colour * diffuseFactor + highlight, 1) (premultiplied: min(C *
// diffuseFactor + highlight * opacity, opacity)); opacity is multiplied by
// opacityFactor (gradient opacity).
void shadeTerms(vec3 p, out float diffuseFactor, out float highlight, out float opacityFactor) {
    vec3 upper = vec3(dims - 1);
    vec3 g = vec3(0.0);
    for (int a = 0; a < 3; ++a) {
        vec3 hi = p, lo = p;
        hi[a] = min(p[a] + 1.0, upper[a]);
        lo[a] = max(p[a] - 1.0, 0.0);
        float span = hi[a] - lo[a];
        if (span > 0.0)
            g[a] = (trilinear(hi) - trilinear(lo)) / span * inverseSpacing[a];
    }
    float magnitude = sqrt(dot(g, g));
    opacityFactor = gradientOpacityOn && gradientOpacityCount > 0 ? gradientOpacity(magnitude * valueScale) : 1.0;
    diffuseFactor = 1.0;
    highlight = 0.0;
    if (!lit)
        return;
    float ramp = min(magnitude * inverseFlat, 1.0);
    float cosine = magnitude > 0.0 ? min(abs(dot(g, lightIndex)) / magnitude, 1.0) : 0.0;
    diffuseFactor = ambient + diffuse * (ramp * cosine + (1.0 - ramp));
    highlight = specular * ramp * pow(cosine, specularPower);
}

// The post-classified table at value v (x: opacity, yzw: colour).
vec4 classified(float v) {
    float u = max(v - storedMin, 0.0);
    int i = max(min(int(u), tableLast - 1), 0);
    vec4 e0 = texelFetch(tableTexture, i);
    return e0 + (u - float(i)) * (texelFetch(tableTexture, i + 1) - e0);
}

// As the CPU pass's classifySample: opacity for one step and shaded colour
// in h, the gradient-opacity factor returned.
float classifySample(vec3 p, float value, out vec4 h) {
    h = classified(value);
    float opacityFactor = 1.0;
    if (h.x > 0.0 && shading) {
        float diffuseFactor, highlight;
        shadeTerms(p, diffuseFactor, highlight, opacityFactor);
        h.yzw = min(h.yzw * diffuseFactor + highlight, vec3(1.0));
    }
    return opacityFactor;
}

#ifdef FOVEA_PREINTEGRATED
float sampleTOf(IndexRay ray, int k) {
    return k < ray.kBegin ? ray.enterT : (k > ray.kEnd ? ray.exitT : float(k) * dt);
}

// The segment table's bilinear read, as the CPU pass's segmentAt.
vec4 segmentAt(float front, float back) {
    float uf = max(front - storedMin, 0.0) * segmentInverseBin, ub = max(back - storedMin, 0.0) * segmentInverseBin;
    int last = segmentPoints - 2;
    int i = min(int(uf), last), j = min(int(ub), last);
    float wf = uf - float(i), wb = ub - float(j);
    vec4 x0 = mix(texelFetch(segmentTexture, ivec2(j, i), 0), texelFetch(segmentTexture, ivec2(j + 1, i), 0), wb);
    vec4 x1 = mix(texelFetch(segmentTexture, ivec2(j, i + 1), 0), texelFetch(segmentTexture, ivec2(j + 1, i + 1), 0), wb);
    return mix(x0, x1, wf);
}

// As the CPU pass's refinesSegment: whether the segment front -> back is refined.
bool refinesSegment(float front, float back) {
    int last = refinePoints - 2;
    int i = min(int(max(front - storedMin, 0.0) * refineInverseBin), last);
    int j = min(int(max(back - storedMin, 0.0) * refineInverseBin), last);
    return texelFetch(refineTexture, ivec2(j, i), 0).r != 0u;
}

// As the CPU pass's compositePart: `h` for `length` steps.
vec4 compositePart(vec4 acc, vec4 h, float opacityFactor, float length) {
    if (length <= 0.0)
        return acc;
    float a = length == 1.0 ? h.x : (length == 0.5 ? 1.0 - sqrt(1.0 - h.x) : 1.0 - pow(1.0 - h.x, length));
    a *= opacityFactor;
    if (a > 0.0) {
        float weight = (1.0 - acc.a) * a;
        acc.rgb += weight * h.yzw;
        acc.a += weight;
    }
    return acc;
}

float segmentLength(IndexRay ray, int k) {
    if (k == ray.kBegin && ray.enterLength > 0.0)
        return 2.0 * ray.enterLength;
    return k > ray.kEnd ? 2.0 * ray.exitLength : 1.0;
}

// As the CPU pass's refinedSegment: refineSteps sub-segments at the field's
// values, each from the sub-segment table and shaded at its back end;
// returns (opacity, premultiplied colour).
vec4 refinedSegment(IndexRay ray, int k, float front, float back, float length) {
    vec3 upper = vec3(dims - 1);
    float t0 = sampleTOf(ray, k - 1), t1 = sampleTOf(ray, k);
    vec4 parts = vec4(0.0);
    float from = front;
    for (int j = 1; j <= refineSteps; ++j) {
        float t = j < refineSteps ? t0 + (t1 - t0) * (float(j) / float(refineSteps)) : t1;
        vec3 q = clamp(ray.o + t * ray.d, vec3(0.0), upper);
        float to = j < refineSteps ? trilinear(q) : back;
        vec4 e = segmentAt(from, to);
        if (length != 1.0 && e.x > 0.0) {
            float a = 1.0 - pow(1.0 - e.x, length);
            e.yzw *= a / e.x;
            e.x = a;
        }
        if (e.x > 0.0 && shading) {
            float diffuseFactor, highlight, opacityFactor;
            shadeTerms(q, diffuseFactor, highlight, opacityFactor);
            e.yzw = min(e.yzw * diffuseFactor + highlight * e.x, vec3(e.x)) * opacityFactor;
            e.x *= opacityFactor;
        }
        if (e.x > 0.0) {
            float rest = 1.0 - parts.x;
            parts += rest * e;
            if (parts.x >= opaque)
                break;
        }
        from = to;
    }
    return parts;
}

// As the CPU pass's marchSegments: the segment into sample k at k, its
// length 1 or the gap to a face; refined where the TF changes across it.
// Each sample is composited once the segments either side of it are known,
// for its halves of those that are not refined (both: its whole step, as
// post-classified). A sample reached by a jump reads the value one sample
// back (which, in a clear block, is invisible itself).
vec4 marchSegments(IndexRay ray) {
    vec4 acc = vec4(0.0);
    int octant = octantOf(ray.d);
    vec3 upper = vec3(dims - 1);
    ivec3 cellMax = max(dims - 2, ivec3(0));
    ivec3 visibleBlock = ivec3(-1);
    int first = ray.kBegin - (ray.enterLength > 0.0 ? 1 : 0);
    int last = ray.kEnd + (ray.exitLength > 0.0 ? 1 : 0);
    float previous = 0.0, pendingFactor = 1.0;
    vec4 pending = vec4(0.0);
    bool known = false, owesBack = false;
    for (int k = first; k <= last;) {
        vec3 p = clamp(ray.o + sampleTOf(ray, k) * ray.d, vec3(0.0), upper);
        if (!known && k > first)
            previous = trilinear(clamp(ray.o + sampleTOf(ray, k - 1) * ray.d, vec3(0.0), upper));
        float value = trilinear(p);
        bool refine = false;
        if (first == last) {
            vec4 e;
            float opacityFactor = classifySample(p, value, e);
            e.x *= opacityFactor;
            acc = vec4(e.x * e.yzw, e.x);
        } else if (k > first) {
            float length = segmentLength(ray, k);
            refine = refinesSegment(previous, value);
            if (known)
                acc = compositePart(acc, pending, pendingFactor,
                                    (owesBack ? 0.5 * segmentLength(ray, k - 1) : 0.0) + (refine ? 0.0 : 0.5 * length));
            if (refine && acc.a < opaque) {
                vec4 e = refinedSegment(ray, k, previous, value, length);
                if (e.x > 0.0) {
                    float rest = 1.0 - acc.a;
                    acc.rgb += rest * e.yzw;
                    acc.a += rest * e.x;
                }
            }
            if (acc.a >= opaque)
                break;
        }
        pendingFactor = classifySample(p, value, pending);
        owesBack = k > first && !refine;
        previous = value;
        known = true;
        int next = k + 1;
        ivec3 cell = min(ivec3(p), cellMax);
        ivec3 block = cell >> BlockShift;
        if (skipping && block != visibleBlock) {
            int dist = clearDistance(cell, octant);
            if (dist > 0) {
                next = skipEmptyBox(ray, cell, dist, k);
                known = next == k + 1;
            } else {
                visibleBlock = block;
            }
        }
        k = next;
        if (k > last && known && owesBack)
            acc = compositePart(acc, pending, pendingFactor, 0.5 * segmentLength(ray, k - 1));
    }
    return acc;
}

#endif

#ifdef FOVEA_PROJECTION
// As the CPU pass's marchProjection: the maximum, minimum or length-weighted
// mean of the samples (face samples included) classified once; MIP and
// MinIP jump the blocks within the table's flat end and stop where the
// table is flat.
vec4 project(IndexRay ray) {
    const bool highest = FOVEA_PROJECTION == 1, average = FOVEA_PROJECTION == 3;
    vec3 upper = vec3(dims - 1);
    ivec3 cellMax = max(dims - 2, ivec3(0));
    ivec3 openBlock = ivec3(-1);
    int octant = octantOf(ray.d);
    float best = highest ? -Infinity : Infinity, sum = 0.0, weight = 0.0;
    int first = ray.kBegin - (ray.enterLength > 0.0 ? 1 : 0);
    int last = ray.kEnd + (ray.exitLength > 0.0 ? 1 : 0);
    // A ray whose samples were all skipped classifies as the flat end they lie in.
    bool seen = first <= last;
    for (int k = first; k <= last;) {
        float t = k < ray.kBegin ? ray.enterT : (k > ray.kEnd ? ray.exitT : float(k) * dt);
        vec3 p = clamp(ray.o + t * ray.d, vec3(0.0), upper);
        if (skipping && !average) {
            ivec3 cell = min(ivec3(p), cellMax);
            ivec3 block = cell >> BlockShift;
            // Blocks in the table's flat end, whatever the extreme: the
            // projection's distance map. (The CPU pass also jumps blocks
            // that cannot beat the running extreme; on llvmpipe that test
            // cost more than it saved: paper's MIP 79 ms without, 112 with.)
            if (block != openBlock) {
                int dist = clearDistance(cell, octant);
                if (dist > 0) {
                    k = skipEmptyBox(ray, cell, dist, k);
                    continue;
                }
                openBlock = block;
            }
        }
        float value = trilinear(p);
        if (average) {
            float length = 1.0;
            if (k <= ray.kBegin)
                length = k < ray.kBegin ? ray.enterLength : ray.firstLength;
            else if (k >= ray.kEnd)
                length = k > ray.kEnd ? ray.exitLength : ray.lastLength;
            sum += value * length;
            weight += length;
        } else {
            best = highest ? max(best, value) : min(best, value);
            if (highest ? best >= projectionStop : projectionStop >= best)
                break;
        }
        ++k;
    }
    if (!seen)
        return vec4(0.0);
    float value = clamp(average ? sum / max(weight, 1e-30) : best, storedMin, storedMin + float(tableLast));
    vec4 e = classified(value);
    return vec4(e.yzw * e.x, e.x);
}
#endif

#if !defined(FOVEA_PREINTEGRATED) && !defined(FOVEA_PROJECTION)
vec4 march(IndexRay ray) {
    vec4 acc = vec4(0.0);
    int octant = octantOf(ray.d);
    vec3 upper = vec3(dims - 1);
    ivec3 cellMax = max(dims - 2, ivec3(0));
    ivec3 visibleBlock = ivec3(-1);
    int last = ray.kEnd + (ray.exitLength > 0.0 ? 1 : 0);
    for (int k = ray.kBegin - (ray.enterLength > 0.0 ? 1 : 0); k <= last;) {
        float t = k < ray.kBegin ? ray.enterT : (k > ray.kEnd ? ray.exitT : float(k) * dt);
        vec3 p = clamp(ray.o + t * ray.d, vec3(0.0), upper);
        ivec3 cell = min(ivec3(p), cellMax);
        // A visible block is looked up once, not at each of its samples.
        ivec3 block = cell >> BlockShift;
        if (skipping && block != visibleBlock) {
            int dist = clearDistance(cell, octant);
            if (dist > 0) {
                k = skipEmptyBox(ray, cell, dist, k);
                continue;
            }
            visibleBlock = block;
        }
        float u = max(trilinear(p) - storedMin, 0.0);
        int i = max(min(int(u), tableLast - 1), 0);
        float w = u - float(i);
        vec4 e0 = texelFetch(tableTexture, i);
        vec4 e = e0 + w * (texelFetch(tableTexture, i + 1) - e0);
        float length = 1.0;
        if (k <= ray.kBegin)
            length = k < ray.kBegin ? ray.enterLength : ray.firstLength;
        else if (k >= ray.kEnd)
            length = k > ray.kEnd ? ray.exitLength : ray.lastLength;
        if (length != 1.0)
            e.x = 1.0 - pow(1.0 - e.x, length);
        if (e.x > 0.0 && shading) {
            float diffuseFactor, highlight, opacityFactor;
            shadeTerms(p, diffuseFactor, highlight, opacityFactor);
            e.yzw = min(e.yzw * diffuseFactor + highlight, vec3(1.0));
            e.x *= opacityFactor;
        }
        if (e.x > 0.0) {
            float weight = (1.0 - acc.a) * e.x;
            acc.rgb += weight * e.yzw;
            acc.a += weight;
            if (acc.a >= opaque)
                break;
        }
        ++k;
    }
    return acc;
}
#endif

void main() {
    // Image row 0 is the first row in memory, so glReadPixels returns the
    // frame top row first, as the CPU pass writes it.
    vec2 pixel = vec2(gl_FragCoord.x, gl_FragCoord.y);
    IndexRay ray = rayThrough(pixel);
#if defined(FOVEA_PROJECTION)
    vec4 acc = project(ray);
#elif defined(FOVEA_PREINTEGRATED)
    vec4 acc = marchSegments(ray);
#else
    vec4 acc = march(ray);
#endif
    fragColor = vec4(acc.rgb + (1.0 - acc.a) * background, 1.0);
}
