#pragma once

// Refined pre-integrated marching (docs/DESIGN.md, "Pre-integrated
// classification"): the segment from sample k - 1 to sample k is
// composited at k; where the TF changes across it, it is refined into
// sub-segments read from the pre-integration table; elsewhere each sample is
// post-classified and composited once the segments either side of it are
// known, for its halves of those not refined. Skipping stays exact: a value
// not read is bounded by its block's range.
#include "march/PostMarch.h"
#include "march/ProjectionMarch.h"

namespace fovea::march {

// The segment table's bilinear read for (front, back) of every lane:
// out = opacity, red, green, blue (premultiplied).
template <class L>
__attribute__((always_inline)) inline void segmentsAt(const MarchContext& c, typename L::F front,
                                                      typename L::F back, typename L::F out[4]) {
    using F = typename L::F;
    const F zero = L::f(0.0f), lowest = L::f(c.storedMin), inverseBin = L::f(c.segmentInverseBin);
    const auto last = L::i(c.segmentPoints - 2);
    const F uf = max(front - lowest, zero) * inverseBin, ub = max(back - lowest, zero) * inverseBin;
    const auto i = min(truncate(uf), last), j = min(truncate(ub), last);
    const F wf = uf - toF(i), wb = ub - toF(j);
    // Entries j and j + 1 of rows i (front) and i + 1: f[ch] holds channel
    // ch at j, f[ch + 4] at j + 1.
    F f[8], b[8];
    segmentRows(c.segments, i * L::i(c.segmentPoints) + j, c.segmentPoints, f, b);
    for (int ch = 0; ch < 4; ++ch)
        out[ch] = lerp<L>(lerp<L>(f[ch], f[ch + 4], wb), lerp<L>(b[ch], b[ch + 4], wb), wf);
}

// refinesSegment for each lane's range lo .. hi, within `lanes`.
template <class L>
typename L::M refineFlags(const MarchContext& c, typename L::F lo, typename L::F hi,
                          typename L::M lanes) {
    using F = typename L::F;
    const F zero = L::f(0.0f), lowest = L::f(c.storedMin), inverseBin = L::f(c.refineInverseBin);
    const auto last = L::i(c.refinePoints - 2);
    auto binOf = [&](F v) { return min(truncate(max(v - lowest, zero) * inverseBin), last); };
    const auto i = binOf(lo), j = binOf(hi);
    // Lanes whose bins lie in one flat run need no flag (i <= j): flags are
    // monotone in the range, so this is exact.
    for (int r = 0; r < c.flatRunCount; ++r)
        lanes = lanes & (gt(L::i(c.flatFirst[r]), i) | gt(j, L::i(c.flatLast[r])));
    if (none(lanes))
        return lanes;
    const auto flags = gatherBytes(c.refine, i * L::i(c.refinePoints - 1) + j, lanes);
    return andNot(eq(flags, L::i(0)), lanes);
}

// Lanes of `lanes` whose segment into sample k comes from or goes to a face
// sample: their opacity becomes segmentOpacity's for segmentLength, colour
// scaled with it (e: opacity, premultiplied colour).
template <class L>
void faceLengths(const IndexRay* rays, typename L::I k, typename L::M lanes, typename L::F* e) {
    if (none(lanes))
        return;
    float a[L::Width], scale[L::Width];
    typename L::Int ks[L::Width];
    L::storeF(a, e[0]);
    L::storeI(ks, k);
    for (int l = 0; l < L::N; ++l)
        scale[l] = 1.0f;
    forLanes<L>(lanes, [&](int l) {
        const float length = segmentLength(rays[l], int64_t(ks[l]));
        if (length != 1.0f) {
            const float opacity = segmentOpacity(a[l], length);
            scale[l] = a[l] > 0.0f ? opacity / a[l] : 0.0f;
            a[l] = opacity;
        }
    });
    e[0] = L::loadF(a);
    const typename L::F s = L::loadF(scale);
    for (int ch = 1; ch < 4; ++ch)
        e[ch] = e[ch] * s;
}

// compositePart for the lanes of `lanes`, each for its `length` (steps),
// `visible` gaining the lanes that showed. h: opacity, shaded colour,
// gradient-opacity factor.
template <class L>
void compositeParts(const MarchContext& c, typename L::M lanes, typename L::F length,
                    const typename L::F h[5], typename L::F acc[4], typename L::M& visible) {
    using F = typename L::F;
    const F zero = L::f(0.0f), one = L::f(1.0f), half = L::f(0.5f);
    const auto some = lanes & gt(length, zero);
    if (none(some))
        return;
    // partOpacity: half a step by the square root, whole steps as they are, others lane by lane.
    F alpha = select(eq(length, half), one - sqrt(one - h[0]), h[0]);
    const auto odd = andNot(eq(length, one) | eq(length, half), some);
    if (any(odd)) {
        float a[L::Width], l[L::Width];
        L::storeF(a, alpha);
        L::storeF(l, length);
        forLanes<L>(odd, [&](int i) { a[i] = segmentOpacity(a[i], l[i]); });
        alpha = L::loadF(a);
    }
    if (c.shading)
        alpha = alpha * h[4];
    const auto shows = gt(alpha, zero) & some;
    compositeLanes<L>(shows, alpha, h[1], h[2], h[3], acc);
    visible = visible | shows;
}

// classifySample for the lanes of `lanes` into h (opacity, shaded colour,
// gradient-opacity factor); the other lanes keep theirs.
template <class L>
void classifyPending(const Packet<L>& p, const typename Packet<L>::Sample& at, typename L::F value,
                     typename L::M lanes, typename L::F h[5]) {
    using F = typename L::F;
    const F zero = L::f(0.0f), one = L::f(1.0f);
    F e[4];
    classify<L>(p.c, value, e[0], e[1], e[2], e[3]);
    F factor = one;
    if (p.c.shading) {
        const auto lit = gt(e[0], zero) & lanes;
        Shade<L> shade;
        if (shadeVisible(p, lit, at, shade)) {
            for (int ch = 1; ch < 4; ++ch)
                e[ch] = select(lit, min(e[ch] * shade.diffuse + shade.specular, one), e[ch]);
            factor = select(lit, shade.opacity, one);
        }
    }
    for (int ch = 0; ch < 4; ++ch)
        h[ch] = select(lanes, e[ch], h[ch]);
    h[4] = select(lanes, factor, h[4]);
}

// composite for one step, for the lanes of `lanes` (rays of one sample).
template <class L>
void compositeOne(const Packet<L>& p, const typename Packet<L>::Sample& at, typename L::F value,
                  typename L::M lanes, typename L::F acc[4], typename L::M& visible) {
    using F = typename L::F;
    const F zero = L::f(0.0f);
    F alpha, red, green, blue;
    classify<L>(p.c, value, alpha, red, green, blue);
    auto shows = gt(alpha, zero) & lanes;
    if (p.c.shading) {
        shadeLanes(p, shows, at, red, green, blue, alpha);
        shows = shows & gt(alpha, zero);
    }
    compositeLanes<L>(shows, alpha, red, green, blue, acc);
    visible = visible | shows;
}

// refinedSegment for the lanes of `lanes` (sample k at `at`, its value
// `back`; the value of sample k - 1 `front`, and where that sample lies and
// its rows in `before` for the lanes of beforeLanes): out = opacity,
// premultiplied colour, shaded; counters.samples counts the values read.
template <class L>
void refineSegments(const Packet<L>& p, typename L::I k, typename L::M lanes,
                    const typename Packet<L>::Sample& at, typename L::F front, typename L::F back,
                    const typename Packet<L>::Sample& before, typename L::M beforeLanes,
                    typename L::F out[4], MarchCounters& counters) {
    using F = typename L::F;
    using M = typename L::M;
    const MarchContext& c = p.c;
    constexpr int Steps = PreintegrationTable::RefineSteps;
    const F zero = L::f(0.0f), one = L::f(1.0f), opaque = L::f(c.opaque);
    const F t0 = p.sampleT(k - L::i(1)), t1 = p.sampleT(k), span = t1 - t0;
    const M face = andNot(gt(k, p.kBegin) & gt(p.kEnd + L::i(1), k), lanes);
    for (int ch = 0; ch < 4; ++ch)
        out[ch] = zero;
    // Every sub-sample and table read first, for all lanes: they do not
    // depend on one another, and issued together their reads overlap
    // instead of waiting in turn. Lanes that stop early read a little for nothing.
    typename Packet<L>::Sample sub[Steps - 1];
    F value[Steps + 1], parts[Steps][4];
    value[0] = front;
    value[Steps] = back;
    for (int j = 1; j < Steps; ++j) {
        sub[j - 1] = p.locate(t0 + span * L::f(float(j) * (1.0f / Steps)));
        value[j] =
            p.valueSharing(sub[j - 1], lanes, c.shading != nullptr, at, lanes, before, beforeLanes);
    }
    for (int j = 0; j < Steps; ++j)
        segmentsAt<L>(c, value[j], value[j + 1], parts[j]);
    M going = lanes;
    for (int j = 1; j <= Steps; ++j) {
        if (j < Steps)
            counters.samples += count(going);
        const typename Packet<L>::Sample& q = j < Steps ? sub[j - 1] : at;
        F* e = parts[j - 1];
        faceLengths<L>(p.rays, k, face & going, e);
        M visible = gt(e[0], zero) & going;
        Shade<L> shade;
        if (c.shading && shadeVisible(p, visible, q, shade)) {
            for (int ch = 1; ch < 4; ++ch)
                e[ch] = min(e[ch] * shade.diffuse + shade.specular * e[0], e[0]) * shade.opacity;
            e[0] = e[0] * shade.opacity;
            visible = visible & gt(e[0], zero);
        }
        const F rest = one - out[0];
        for (int ch = 0; ch < 4; ++ch)
            out[ch] = select(visible, out[ch] + rest * e[ch], out[ch]);
        going = andNot(visible & ge(out[0], opaque), going);
        if (none(going))
            break;
    }
}

template <class L>
void marchSegments(const MarchContext& c, const IndexRay* rays, Rgba* out,
                   MarchCounters& counters) {
    using F = typename L::F;
    using I = typename L::I;
    using M = typename L::M;
    using Sample = typename Packet<L>::Sample;
    const Packet<L> p(c, rays);
    const F zero = L::f(0.0f), one = L::f(1.0f), half = L::f(0.5f), opaque = L::f(c.opaque);
    const I oneI = L::i(1);
    const M single = eq(p.kFirst, p.kLast); // a ray of one sample
    I k = p.kFirst;
    F acc[4] = {zero, zero, zero, zero}, previous = zero;
    F pending[5] = {zero, zero, zero, zero, one}; // classifySample of sample k - 1
    M done = L::none(), known = L::none();        // known: previous and pending hold sample k - 1
    M owesBack = L::none(); // pending's half of the segment before it is still to composite
    typename Packet<L>::DistanceMemo distances = Packet<L>::noBlocksYet();
    Sample last{}; // sample k - 1 where known: the cell rows refinement may share
    // A march of one ray (picking) records the sample whose composite made it opaque.
    auto recordStop = [&](M composited, I sample) {
        if (L::N != 1 || counters.stoppedAt >= 0 || none(composited & ge(acc[3], opaque)))
            return;
        typename L::Int at[L::Width];
        L::storeI(at, sample);
        counters.stoppedAt = int64_t(at[0]);
    };
    for (;;) {
        const M live = p.liveLanes(k, done);
        if (none(live))
            break;
        const M pastFirst = gt(k, p.kFirst) & live;
        Sample at = p.locate(p.sampleT(k));
        I next = k + oneI;
        M clear = L::none();
        if (c.distance)
            clear = p.clearJump(at, live, next, distances);
        // What the segment into k may span: the values known, else their blocks' ranges.
        const M unknownFront = andNot(known, pastFirst);
        // A clear sample whose sample before lies in a clear block too adds
        // nothing, refined or not: a step spans at most adjacent blocks,
        // whose ranges overlap, so every value between the two is within a
        // bin of an invisible TF. Only one after a read sample is bounded.
        const M clearBack = clear & ((pastFirst & known) | andNot(p.adjacentSteps, pastFirst));
        F lo = previous, hi = previous;
        Sample prior{};
        const M bounded = andNot(clear & p.adjacentSteps, unknownFront);
        if (any(bounded)) {
            prior = p.locate(p.sampleT(k - oneI));
            p.blockRanges(prior, bounded, lo, hi);
        }
        M read = andNot(clear, live);
        if (any(clearBack)) {
            // A clear sample is read only when the segment into it may be refined.
            F backLo = zero, backHi = zero;
            p.blockRanges(at, clearBack, backLo, backHi);
            read = read | refineFlags<L>(c, min(lo, backLo), max(hi, backHi), clearBack);
        }
        const M owed = known & pastFirst; // sample k - 1 is pending
        if (none(read) && none(owed)) {
            k = next;
            counters.skips += count(clear);
            known = L::none();
            continue;
        }
        p.prefetchAhead(k, read);
        const F value = p.value(at, read, c.shading != nullptr);
        counters.samples += count(read);
        M refine = L::none(), fetch = L::none();
        const M pair = pastFirst & read;
        if (any(pair)) {
            const M maybe = refineFlags<L>(c, min(lo, value), max(hi, value), pair);
            fetch = maybe & unknownFront;
            if (any(fetch)) { // reached by a jump: the value one sample back
                previous = select(fetch, p.value(prior, fetch, false), previous);
                counters.samples += count(fetch);
            }
            // Lanes whose front was known have their exact flag in maybe already.
            refine = andNot(fetch, maybe);
            if (any(fetch))
                refine =
                    refine | refineFlags<L>(c, min(previous, value), max(previous, value), fetch);
        }
        M visible = L::none();
        const M alone = single & read;
        if (any(alone)) { // a ray of one sample: its sample for one step
            compositeOne(p, at, value, alone, acc, visible);
            recordStop(visible, k);
        }
        // Sample k - 1: its halves of the segments either side that are not refined.
        const F segment = p.segmentLengths(k);
        const M flush = andNot(single, pastFirst & known);
        if (any(flush)) {
            const F backPart = keep(owesBack, half * p.segmentLengths(k - oneI));
            const F forwardPart = keep(andNot(refine, L::all()), half * segment);
            compositeParts<L>(c, flush, backPart + forwardPart, pending, acc, visible);
            recordStop(visible, k - oneI);
        }
        const M stillOpen = andNot(visible & ge(acc[3], opaque), refine);
        if (any(stillOpen)) {
            // Sample k - 1's rows: last step's, or the fetched ones (read
            // without the gradient's neighbours, so not shared when shading).
            M beforeLanes = owed;
            Sample before = last;
            if (!c.shading && any(fetch)) {
                before.cx = select(fetch, prior.cx, before.cx);
                before.cy = select(fetch, prior.cy, before.cy);
                before.cz = select(fetch, prior.cz, before.cz);
                for (int r = 0; r < 4; ++r)
                    before.rows.rows[r] = select(fetch, prior.rows.rows[r], before.rows.rows[r]);
                beforeLanes = beforeLanes | fetch;
            }
            F parts[4];
            refineSegments(p, k, stillOpen, at, previous, value, before, beforeLanes, parts,
                           counters);
            const M shows = stillOpen & gt(parts[0], zero);
            const F rest = one - acc[3];
            for (int ch = 0; ch < 4; ++ch) {
                const F x = ch == 3 ? parts[0] : parts[ch + 1];
                acc[ch] = select(shows, acc[ch] + rest * x, acc[ch]);
            }
            recordStop(shows, k);
            visible = visible | shows;
        }
        done = done | (ge(acc[3], opaque) & visible);
        // Sample k, pending until the segment after it is known.
        const M classified = andNot(single | done, read);
        if (any(classified))
            classifyPending(p, at, value, classified, pending);
        owesBack = andNot(refine, pastFirst);
        previous = select(read, value, previous);
        known = read;
        last = at;
        // Clear lanes jump now, unless they just stopped; one that jumped
        // past sample k + 1 no longer knows its previous value.
        const M jumping = andNot(done, clear);
        counters.skips += count(jumping);
        known = andNot(jumping & gt(next, k + oneI), known);
        k = next;
        // Lanes past their last sample: its half of the segment before it.
        const M ending = andNot(done, known & owesBack & gt(k, p.kLast));
        if (any(ending)) {
            M ended = L::none();
            compositeParts<L>(c, ending, half * p.segmentLengths(k - oneI), pending, acc, ended);
            recordStop(ended, k - oneI);
        }
    }
    store<L>(acc, out);
}

// A packet of L::N rays: projected, pre-integrated or post-classified as c says.
// `counters` (and marchSamples' and marchSegments') is the march's own:
// stores to the caller's could alias the context's 64-bit fields and make
// every use of them read them again.
template <class L>
void marchRays(const MarchContext& c, const IndexRay* rays, Rgba* out, MarchCounters& total) {
    MarchCounters counters;
    if (isProjection(c.blend))
        marchProjection<L>(c, rays, out, counters);
    else if (c.segments)
        marchSegments<L>(c, rays, out, counters);
    else
        marchSamples<L>(c, rays, out, counters);
    total.samples += counters.samples;
    total.skips += counters.skips;
    if (counters.stoppedAt >= 0)
        total.stoppedAt = counters.stoppedAt;
}

} // namespace fovea::march
