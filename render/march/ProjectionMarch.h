#pragma once

// Projection marching (docs/DESIGN.md, "Projection modes"): each lane keeps
// the maximum (MIP), minimum (MinIP) or length-weighted mean (average) of
// its samples, face samples included, and maps that one value through the
// uncorrected TF at the end. MIP and MinIP jump over blocks within the
// table's flat end (the projection's empty-space map) and blocks whose
// value range cannot beat the lane's running extreme, and stop once the
// extreme lies where the table is flat: none of it changes a pixel.
#include "march/PostMarch.h"

namespace fovea::march {

// Each lane's last block and its range, so that a lane staying in its block
// does not read the range again.
template <class L> struct RangeMemo {
    typename L::I block;
    typename L::F lo, hi;
};

template <class L>
void marchProjection(const MarchContext& c, const IndexRay* rays, Rgba* out,
                     MarchCounters& counters) {
    using F = typename L::F;
    using I = typename L::I;
    using M = typename L::M;
    const Packet<L> p(c, rays);
    const bool highest = c.blend == Blend::Mip, average = c.blend == Blend::Average;
    const F zero = L::f(0.0f), one = L::f(1.0f), margin = L::f(ProjectionSkipMargin);
    const F stop = L::f(c.projectionStop), floor = L::f(c.projectionFloor);
    F best = L::f(highest ? -__builtin_inff() : __builtin_inff()), sum = zero, weight = zero;
    I k = p.kFirst;
    // Every ray with a sample has a value, read or skipped: a ray whose
    // samples were all skipped classifies as the flat end they lie in.
    M done = L::none();
    const M seen = andNot(gt(p.kFirst, p.kLast), L::all());
    RangeMemo<L> memo{L::i(-1), zero, zero};
    typename Packet<L>::DistanceMemo distances = Packet<L>::noBlocksYet();
    for (;;) {
        const M live = p.liveLanes(k, done);
        if (none(live))
            break;
        typename Packet<L>::Sample at = p.locate(p.sampleT(k));
        const I kNow = k;
        I next = k + L::i(1);
        M sampled = live;
        if (c.blockRanges && !average) {
            // Blocks within the table's flat end, whatever the extreme: the
            // map's long jumps (c.distance); then the block's range against
            // the lane's extreme.
            const M clear = c.distance ? p.clearJump(at, live, next, distances) : L::none();
            const M open = andNot(clear, live);
            const I block = p.blockOf(at.cx, at.cy, at.cz);
            const M moved = andNot(eq(block, memo.block), open);
            if (any(moved)) {
                p.blockRanges(at, moved, memo.lo, memo.hi);
                memo.block = select(moved, block, memo.block);
            }
            // Lanes whose block cannot raise the maximum (lower the minimum)
            // past what the table tells apart.
            const M beaten = (highest ? ge(max(best, floor), memo.hi + margin)
                                      : ge(memo.lo - margin, min(best, floor))) & open;
            if (any(beaten))
                next = select(beaten, p.jumpPast(at, L::i(1), next), next);
            counters.skips += count(clear | beaten);
            sampled = andNot(clear | beaten, live);
        }
        k = next;
        if (none(sampled))
            continue;
        p.prefetchAhead(kNow, sampled);
        const F value = p.value(at, sampled, false);
        counters.samples += count(sampled);
        if (average) {
            // The face samples and the first and last t_k stand for other
            // lengths than a step (sampleLength), lane by lane.
            F length = one;
            const M atFace = andNot(gt(kNow, p.kBegin) & gt(p.kEnd, kNow), sampled);
            if (any(atFace)) {
                float l[L::Width];
                typename L::Int ks[L::Width];
                L::storeF(l, length);
                L::storeI(ks, kNow);
                forLanes<L>(atFace, [&](int i) { l[i] = sampleLength(rays[i], int64_t(ks[i])); });
                length = L::loadF(l);
            }
            sum = select(sampled, sum + value * length, sum);
            weight = select(sampled, weight + length, weight);
            continue;
        }
        const F extreme = highest ? max(best, value) : min(best, value);
        // A march of one ray (picking): the sample where its extreme lies.
        if (L::N == 1 && any(sampled & (highest ? gt(value, best) : gt(best, value)))) {
            typename L::Int ks[L::Width];
            L::storeI(ks, kNow);
            counters.stoppedAt = int64_t(ks[0]);
        }
        best = select(sampled, extreme, best);
        done = done | (sampled & (highest ? ge(best, stop) : ge(stop, best)));
    }
    F value = average ? sum / select(gt(weight, zero), weight, one) : best;
    // Within the table's range, so that a ray stopped at projectionStop and
    // one that went on to a rounding error above the top classify alike.
    value = min(max(value, L::f(c.storedMin)), L::f(c.storedMin + float(c.tableLast)));
    F alpha, red, green, blue;
    classify<L>(c, value, alpha, red, green, blue);
    const M shows = seen & gt(alpha, zero);
    F acc[4] = {keep(shows, red * alpha), keep(shows, green * alpha), keep(shows, blue * alpha),
                keep(shows, alpha)};
    store<L>(acc, out);
}

} // namespace fovea::march
