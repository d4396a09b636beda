#pragma once

// What the march shares across its lanes (docs/DESIGN.md, "One march over
// lane types"): the rays of a packet in registers, where each lane's sample
// k lies, its cell and voxel pairs, the trilinear value, the prefetch, the
// jump out of a clear box. Written once over a lane type L (ScalarLanes.h,
// Avx2Lanes.h, Avx512Lanes.h), whose operations keep the order of every
// float operation, so that all instantiations give the same bytes.
#include "EmptySpaceMap.h"
#include "MinMaxBlocks.h"
#include "RayMarch.h"

#include <cstdint>

namespace fovea::march {

// The voxel pairs of a sample's cell: rows (y, z), (y + 1, z), (y, z + 1),
// (y + 1, z + 1), each holding x and x + 1. Read for a gradient, each row
// comes four voxels wide: below and above hold v(x - 1) and v(x + 2), the x
// differences' neighbours, for the lanes with a voxel on either side along x.
template <class L> struct CellRows {
    typename L::I base; // voxel index of the cell's first corner
    typename L::I rows[4], below[4], above[4];
};

// Lanes whose cell index v has a voxel below it and two above: 1 <= v and v + 2 <= n - 1.
template <class L> typename L::M insideAlong(typename L::I v, int64_t n) {
    return gt(v, L::i(0)) & gt(L::i(n - 2), v);
}

template <class L> typename L::F lerp(typename L::F a, typename L::F b, typename L::F t) {
    return a + t * (b - a);
}

// Fetches the cache line at `at` into every level. An asm statement, not
// _mm_prefetch: GCC 12's dead-code pass dropped the builtin once the
// addresses came out of the lanes' vector (the march then waited on every
// first voxel read: 10 % slower). A prefetch never faults.
static inline __attribute__((always_inline)) void prefetchLine(uintptr_t at) {
    asm volatile("prefetcht0 (%0)" : : "r"(at));
}

// Calls f(lane) for each lane set in m.
template <class L, class Fn> void forLanes(typename L::M m, Fn&& f) {
    for (unsigned b = bits(m); b; b &= b - 1)
        f(__builtin_ctz(b));
}

template <class L> struct Packet {
    using F = typename L::F;
    using I = typename L::I;
    using M = typename L::M;
    using Int = typename L::Int;
    static constexpr int N = L::N;

    // One sample per lane: where it lies, its cell and its voxel rows.
    struct Sample {
        F px, py, pz, fx, fy, fz;
        I cx, cy, cz;
        CellRows<L> rows;
    };
    // Each lane's last block and its distance entry. A step is shorter than
    // a block, so a lane often stays in the block of its step before, whose
    // entry is the same (a lane's octant never changes) and is not read
    // again: paper and paper-vhf skip 16-19 % of their distance reads.
    struct DistanceMemo {
        I block, dist;
    };
    // No block yet. (A function, not member initialisers: the implicit
    // constructor would be compiled without the kernel's target.)
    static DistanceMemo noBlocksYet() { return {L::i(-1), L::i(0)}; }

    const MarchContext& c;
    const IndexRay* rays;
    F ox, oy, oz, dx, dy, dz, invX, invY, invZ, enterT, exitT, enterLength, exitLength;
    I kBegin, kEnd, kFirst, kLast, octantBase;
    M adjacentSteps; // lanes whose step moves at most a block along every axis (stepsStayAdjacent)
    // The context's sizes as lanes, read once: the march's stores to its
    // counters could alias the context's 64-bit fields, so the compiler
    // would read them again at every use.
    F dtLanes, perStep, upper[3];
    I cellMax[3], windowLo[3], strideY, strideZ, blockDimX, blockDimY;
    int64_t sx, sy, sz;

    Packet(const MarchContext& context, const IndexRay* r) : c(context), rays(r) {
        constexpr std::size_t W = L::Width;
        float o[3][W], d[3][W], enter[W], exit[W], enterLen[W], exitLen[W];
        Int begin[W], end[W], first[W], last[W], octant[W];
        unsigned adjacent = 0;
        for (int l = 0; l < N; ++l) {
            for (int a = 0; a < 3; ++a) {
                o[a][l] = r[l].o[a];
                d[a][l] = r[l].d[a];
            }
            const bool empty = r[l].kBegin > r[l].kEnd;
            begin[l] = empty ? 1 : Int(r[l].kBegin); // wide lanes: the caller keeps k inside +-2^30
            end[l] = empty ? 0 : Int(r[l].kEnd);
            first[l] = empty ? 1 : Int(firstSample(r[l]));
            last[l] = empty ? 0 : Int(lastSample(r[l]));
            enter[l] = r[l].enterT;
            exit[l] = r[l].exitT;
            enterLen[l] = r[l].enterLength;
            exitLen[l] = r[l].exitLength;
            octant[l] =
                Int(EmptySpaceMap::octantOf(r[l].d[0], r[l].d[1], r[l].d[2]) * c.blockCount);
            adjacent |= stepsStayAdjacent(c, r[l]) ? 1u << l : 0u;
        }
        ox = L::loadF(o[0]);
        oy = L::loadF(o[1]);
        oz = L::loadF(o[2]);
        dx = L::loadF(d[0]);
        dy = L::loadF(d[1]);
        dz = L::loadF(d[2]);
        kBegin = L::loadI(begin);
        kEnd = L::loadI(end);
        kFirst = L::loadI(first);
        kLast = L::loadI(last);
        octantBase = L::loadI(octant);
        enterT = L::loadF(enter);
        exitT = L::loadF(exit);
        enterLength = L::loadF(enterLen);
        exitLength = L::loadF(exitLen);
        adjacentSteps = L::fromBits(adjacent);
        invX = L::f(1.0f) / dx;
        invY = L::f(1.0f) / dy;
        invZ = L::f(1.0f) / dz;
        dtLanes = L::f(c.dt);
        perStep = L::f(1.0f / c.dt);
        for (int a = 0; a < 3; ++a) {
            upper[a] = L::f(c.upper[a]);
            cellMax[a] = L::i(c.cellMax[a]);
            windowLo[a] = L::i(c.windowLo[a]);
        }
        sx = c.stride[0];
        sy = c.stride[1];
        sz = c.stride[2];
        strideY = L::i(sy);
        strideZ = L::i(sz);
        blockDimX = L::i(c.blockDims[0]);
        blockDimY = L::i(c.blockDims[1]);
    }

    F dt() const { return dtLanes; }
    static F position(F t, F o, F d, F up) { return min(max(o + t * d, L::f(0.0f)), up); }
    static I cellOf(F p, I cellMax) { return min(truncate(p), cellMax); }
    // windowIndex of each lane's voxel (x, y, z).
    I voxelIndex(I x, I y, I z) const {
        return (x - windowLo[0]) + strideY * (y - windowLo[1]) + strideZ * (z - windowLo[2]);
    }
    // sampleT: the face samples sit just before kBegin and after kEnd.
    F sampleT(I k) const {
        return select(gt(k, kEnd), exitT, select(gt(kBegin, k), enterT, toF(k) * dt()));
    }

    Sample locate(F t) const {
        Sample p;
        p.px = position(t, ox, dx, upper[0]);
        p.py = position(t, oy, dy, upper[1]);
        p.pz = position(t, oz, dz, upper[2]);
        p.cx = cellOf(p.px, cellMax[0]);
        p.cy = cellOf(p.py, cellMax[1]);
        p.cz = cellOf(p.pz, cellMax[2]);
        return p;
    }

    // About half the marching time went into waiting on the first voxel
    // gather. Fetching the lines of the sample two steps on while this one is
    // worked on made paper and angio 720x380 about 10 % faster side by side.
    // A shaded sample also reads the rows around its cell; walking an axial
    // view down the image, the row at y - 1 is the one no earlier ray has
    // touched: every lane fetches it, and the packet's two end lanes the
    // cell's other neighbour rows (the lanes between share their lines).
    static constexpr int PrefetchSteps = 2;
    void prefetchAhead(I kNow, M lanes) const {
        const F t = toF(kNow + L::i(PrefetchSteps)) * dt();
        Int index[L::Width];
        L::storeI(index, voxelIndex(cellOf(position(t, ox, dx, upper[0]), cellMax[0]),
                                    cellOf(position(t, oy, dy, upper[1]), cellMax[1]),
                                    cellOf(position(t, oz, dz, upper[2]), cellMax[2])));
        // Two steps on may lie outside a window: a prefetch does not fault,
        // and the address is formed without pointer arithmetic.
        const uintptr_t base = reinterpret_cast<uintptr_t>(c.voxels);
        const bool shaded = c.shading != nullptr;
        const intptr_t around[] = {-sy,         sz - sy, sy,      sy + sz, 2 * sy,
                                   2 * sy + sz, -sz,     sy - sz, 2 * sz,  sy + 2 * sz};
        forLanes<L>(lanes, [&](int l) {
            const uintptr_t at = base + uintptr_t(2 * intptr_t(index[l]));
            prefetchLine(at);
            prefetchLine(at + uintptr_t(2 * sz));
            if (!shaded)
                return;
            for (int r = 0; r < (l == 0 || l == N - 1 ? 10 : 2); ++r)
                prefetchLine(at + uintptr_t(2 * around[r]));
        });
    }

    // The cell's rows for `lanes` (voxel pairs), or four voxels wide for the
    // lanes inside along x when the gradient will be taken from them (its x
    // differences then need no further read: 8 of the 16 a gradient takes).
    void readRows(CellRows<L>& rows, I cx, M lanes, bool forGradient) const {
        const I offset[4] = {L::i(0), strideY, strideZ, strideY + strideZ};
        if (!forGradient) {
            for (int r = 0; r < 4; ++r)
                rows.rows[r] = gatherPairsInto(L::i(0), c.voxels, rows.base + offset[r], lanes, sx);
            return;
        }
        const M wide = lanes & insideAlong<L>(cx, c.n[0]);
        const M narrow = andNot(wide, lanes);
        const bool anyNarrow = any(narrow);
        for (int r = 0; r < 4; ++r) {
            const I at = rows.base + offset[r];
            gatherWide(c.voxels, at, wide, sx, rows.rows[r], rows.below[r], rows.above[r]);
            if (anyNarrow)
                rows.rows[r] = gatherPairsInto(rows.rows[r], c.voxels, at, narrow, sx);
        }
    }
    // The trilinear value of each lane of `lanes` (its rows read as readRows).
    F value(Sample& p, M lanes, bool forGradient) const {
        p.rows.base = voxelIndex(p.cx, p.cy, p.cz);
        readRows(p.rows, p.cx, lanes, forGradient);
        return interpolate(p);
    }
    // As value, but a lane whose cell is that of `a` (within aLanes) or of
    // `b` (within bLanes), read alike, takes that sample's rows. On steep a
    // third of a refined segment's sub-sample lanes lie in the cell of one
    // of its ends, and a quarter of the sub-samples need no read at all.
    F valueSharing(Sample& p, M lanes, bool forGradient, const Sample& a, M aLanes, const Sample& b,
                   M bLanes) const {
        auto sameCell = [&](const Sample& q, M within) {
            return eq(p.cx, q.cx) & eq(p.cy, q.cy) & eq(p.cz, q.cz) & within & lanes;
        };
        const M fromA = sameCell(a, aLanes), fromB = andNot(fromA, sameCell(b, bLanes));
        const M reads = andNot(fromA | fromB, lanes);
        if (none(reads))
            p.rows = a.rows;
        p.rows.base = voxelIndex(p.cx, p.cy, p.cz);
        if (any(reads))
            readRows(p.rows, p.cx, reads, forGradient);
        auto take = [&](const CellRows<L>& from, M m) {
            if (none(m))
                return;
            for (int r = 0; r < 4; ++r) {
                p.rows.rows[r] = select(m, from.rows[r], p.rows.rows[r]);
                if (forGradient) {
                    p.rows.below[r] = select(m, from.below[r], p.rows.below[r]);
                    p.rows.above[r] = select(m, from.above[r], p.rows.above[r]);
                }
            }
        };
        take(a.rows, fromA);
        take(b.rows, fromB);
        return interpolate(p);
    }
    // The trilinear value of each lane from the rows in p.
    F interpolate(Sample& p) const {
        p.fx = p.px - toF(p.cx);
        p.fy = p.py - toF(p.cy);
        p.fz = p.pz - toF(p.cz);
        auto lerpX = [&](I pair) {
            const I lo = low16(pair);
            return toF(lo) + p.fx * toF(high16(pair) - lo);
        };
        const F c00 = lerpX(p.rows.rows[0]), c10 = lerpX(p.rows.rows[1]);
        const F c01 = lerpX(p.rows.rows[2]), c11 = lerpX(p.rows.rows[3]);
        const F c0 = c00 + p.fy * (c10 - c00);
        const F c1 = c01 + p.fy * (c11 - c01);
        return c0 + p.fz * (c1 - c0);
    }

    I blockOf(I cx, I cy, I cz) const {
        constexpr int Shift = MinMaxBlocks::BlockShift;
        return shiftRight(cx, Shift) +
               blockDimX * (shiftRight(cy, Shift) + blockDimY * shiftRight(cz, Shift));
    }
    // Each lane's block's range of stored values (blockRange), for `lanes`.
    void blockRanges(const Sample& p, M lanes, F& lo, F& hi) const {
        const I r = gatherInts(c.blockRanges, blockOf(p.cx, p.cy, p.cz), lanes);
        lo = select(lanes, toF(low16(r)), lo); // min | max << 16
        hi = select(lanes, toF(high16(r)), hi);
    }

    // Ray parameter where each lane leaves, along one axis, the clear cube of
    // `dist` blocks that starts at its block and extends along its octant,
    // shrunk by a margin; +inf when the ray does not move along the axis.
    static F emptyBoxExit(I cell, I dist, F o, F d, F inv) {
        constexpr int Shift = MinMaxBlocks::BlockShift;
        const F margin = L::f(0.01f);
        const I block = shiftRight(cell, Shift);
        const F lo = toF(shiftLeft(block - dist + L::i(1), Shift)) + margin;
        const F hi = toF(shiftLeft(block + dist, Shift)) - margin;
        const F t = (select(gt(d, L::f(0.0f)), hi, lo) - o) * inv;
        return select(eq(d, L::f(0.0f)), L::f(__builtin_inff()), t);
    }
    // For `live` lanes in a clear block: the next sample index past their
    // clear cube (in `next`, others keep theirs); returns the clear lanes.
    M clearJump(const Sample& p, M live, I& next, DistanceMemo& memo) const {
        const I block = blockOf(p.cx, p.cy, p.cz);
        const M moved = andNot(eq(block, memo.block), live);
        if (any(moved)) {
            memo.dist =
                select(moved, gatherBytes(c.distance, octantBase + block, moved), memo.dist);
            memo.block = select(moved, block, memo.block);
        }
        const M clear = gt(memo.dist, L::i(0)) & live;
        if (none(clear))
            return clear;
        // Any conservative jump gives the same pixels (skipped samples are clear).
        next = select(clear, jumpPast(p, memo.dist, next), next);
        return clear;
    }
    // The first sample index past each lane's cube of `dist` blocks from its
    // block along its octant (emptyBoxExit), and at least `next`; no further
    // than the exit face sample, which a lane on it passes.
    I jumpPast(const Sample& p, I dist, I next) const {
        const F tExit = min(min(emptyBoxExit(p.cx, dist, ox, dx, invX),
                                emptyBoxExit(p.cy, dist, oy, dy, invY)),
                            emptyBoxExit(p.cz, dist, oz, dz, invZ));
        const F kExit = min(floor(tExit * perStep), L::f(1e9f));
        return max(min(truncate(kExit) + L::i(1), kEnd + L::i(1)), next);
    }

    // segmentLength of each lane's segment into sample k (k past the lane's first sample).
    F segmentLengths(I k) const {
        const F two = L::f(2.0f);
        const M atEnter = andNot(eq(enterLength, L::f(0.0f)), eq(k, kBegin));
        return select(atEnter, two * enterLength,
                      select(gt(k, kEnd), two * exitLength, L::f(1.0f)));
    }
    // Lanes that still march: not stopped early and not past their last sample.
    M liveLanes(I k, M done) const { return andNot(done | gt(k, kLast), L::all()); }
};

template <class L> void store(const typename L::F acc[4], Rgba* out) {
    float v[4][L::Width];
    for (int ch = 0; ch < 4; ++ch)
        L::storeF(v[ch], acc[ch]);
    for (int l = 0; l < L::N; ++l)
        out[l] = {v[0][l], v[1][l], v[2][l], v[3][l]};
}

} // namespace fovea::march
