#pragma once

// Post-classified marching (docs/DESIGN.md, "The optical model"): each
// sample classified by its own value, shaded where the scene is, composited
// front to back, the ray stopped once opaque, clear blocks jumped.
#include "march/Shade.h"

namespace fovea::march {

// The post-classified opacity and colour of each lane's value.
template <class L>
void classify(const MarchContext& c, typename L::F value, typename L::F& alpha, typename L::F& red,
              typename L::F& green, typename L::F& blue) {
    using F = typename L::F;
    const F u = max(value - L::f(c.storedMin), L::f(0.0f));
    const auto i = min(truncate(u), L::i(c.tableLast - 1));
    const F w = u - toF(i);
    F t[8]; // a0, a1, r0, r1, g0, g1, b0, b1
    tableRows(c.table, i, t);
    auto channel = [&](F v0, F v1) { return v0 + w * (v1 - v0); };
    alpha = channel(t[0], t[1]);
    red = channel(t[2], t[3]);
    green = channel(t[4], t[5]);
    blue = channel(t[6], t[7]);
}

// Composites colour (red, green, blue) at opacity alpha behind acc for the
// lanes of `shows`.
template <class L>
void compositeLanes(typename L::M shows, typename L::F alpha, typename L::F red,
                    typename L::F green, typename L::F blue, typename L::F acc[4]) {
    const typename L::F weight = (L::f(1.0f) - acc[3]) * alpha;
    acc[0] = select(shows, acc[0] + weight * red, acc[0]);
    acc[1] = select(shows, acc[1] + weight * green, acc[1]);
    acc[2] = select(shows, acc[2] + weight * blue, acc[2]);
    acc[3] = select(shows, acc[3] + weight, acc[3]);
}

// Every lane walks its own samples: a lane in a clear block jumps on while
// the others sample, so a packet takes as many steps as its longest ray
// needs, not as many as all its rays together. counters.stoppedAt is lane
// 0's (a march of one ray: picking).
template <class L>
void marchSamples(const MarchContext& c, const IndexRay* rays, Rgba* out, MarchCounters& counters) {
    using F = typename L::F;
    using I = typename L::I;
    using M = typename L::M;
    const Packet<L> p(c, rays);
    const F zero = L::f(0.0f);
    I k = p.kFirst;
    F acc[4] = {zero, zero, zero, zero};
    M done = L::none(); // lanes stopped by early termination
    typename Packet<L>::DistanceMemo distances = Packet<L>::noBlocksYet();
    for (;;) {
        const M live = p.liveLanes(k, done);
        if (none(live))
            break;
        typename Packet<L>::Sample at = p.locate(p.sampleT(k));
        const I kNow = k;
        // The lanes that take a sample: the live ones outside clear blocks
        // (a sample in a clear block has opacity 0; leaving it out changes nothing).
        M sampled = live;
        I next = k + L::i(1);
        if (c.distance) {
            const M clear = p.clearJump(at, live, next, distances);
            counters.skips += count(clear);
            sampled = andNot(clear, live);
        }
        k = next;
        if (none(sampled))
            continue;
        p.prefetchAhead(kNow, sampled);
        const F value = p.value(at, sampled, c.shading != nullptr);
        counters.samples += count(sampled);

        F alpha, red, green, blue;
        classify<L>(c, value, alpha, red, green, blue);
        // Face samples and the first and last t_k stand for other lengths
        // than a step: the few lanes there take sampleOpacity one by one.
        const M atFace = andNot(gt(kNow, p.kBegin) & gt(p.kEnd, kNow), sampled);
        if (any(atFace)) {
            float a[L::Width];
            typename L::Int ks[L::Width];
            L::storeF(a, alpha);
            L::storeI(ks, kNow);
            forLanes<L>(atFace,
                        [&](int l) { a[l] = sampleOpacity(rays[l], int64_t(ks[l]), a[l]); });
            alpha = L::loadF(a);
        }
        M visible = gt(alpha, zero) & sampled;
        if (c.shading) {
            shadeLanes(p, visible, at, red, green, blue, alpha);
            visible = visible & gt(alpha, zero); // gradient opacity may clear it
        }
        compositeLanes<L>(visible, alpha, red, green, blue, acc);
        const M stop = ge(acc[3], L::f(c.opaque)) & visible;
        if (L::N == 1 && any(stop)) { // a march of one ray (picking): where it became opaque
            typename L::Int ks[L::Width];
            L::storeI(ks, kNow);
            counters.stoppedAt = int64_t(ks[0]);
        }
        done = done | stop;
    }
    store<L>(acc, out);
}

} // namespace fovea::march
