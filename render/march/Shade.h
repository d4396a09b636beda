#pragma once

// Gradient shading over lane types (docs/DESIGN.md, "Shading"): VTK's
// headlight terms from the gradient of the trilinear field, chosen axis by
// axis and lane by lane (the cell's central differences where the cell has
// a voxel below it and two above along the axis, else the field's clamped
// difference next to the face).
#include "march/Packet.h"

namespace fovea::march {

template <class L> struct Shade { typename L::F diffuse, specular, opacity; };

// The cell components of the gradient, in stored units per index step:
// component a for the lanes of along[a], from the cell's rows (read wide,
// so every lane of along[0] has its x neighbours in them) and, along y and
// z, the rows beyond them.
template <class L>
void cellComponents(const Packet<L>& p, const typename L::M along[3], const CellRows<L>& cell,
                    typename L::F fx, typename L::F fy, typename L::F fz, typename L::F g[3]) {
    using F = typename L::F;
    using I = typename L::I;
    const int64_t sy = p.sy, sz = p.sz;
    auto gather = [&](int64_t offset, typename L::M lanes) {
        return gatherPairsInto(L::i(0), p.c.voxels, cell.base + L::i(offset), lanes, p.sx);
    };
    auto difference = [](I hi, I lo) { return toF(hi - lo) * L::f(0.5f); };
    F q[3][8];                    // per component, corners k = dx + 2 dy + 4 dz
    for (int r = 0; r < 4; ++r) { // x: v(x + 1) - v(x - 1) and v(x + 2) - v(x)
        q[0][2 * r] = difference(high16(cell.rows[r]), cell.below[r]);
        q[0][2 * r + 1] = difference(cell.above[r], low16(cell.rows[r]));
    }
    const bool alongY = any(along[1]), alongZ = any(along[2]);
    for (int dz = 0; dz < 2 && alongY; ++dz) { // y: rows y - 1 and y + 2
        const I below = gather(dz * sz - sy, along[1]), above = gather(dz * sz + 2 * sy, along[1]);
        const I& y0 = cell.rows[2 * dz];
        const I& y1 = cell.rows[2 * dz + 1];
        q[1][4 * dz] = difference(low16(y1), low16(below));
        q[1][4 * dz + 1] = difference(high16(y1), high16(below));
        q[1][4 * dz + 2] = difference(low16(above), low16(y0));
        q[1][4 * dz + 3] = difference(high16(above), high16(y0));
    }
    for (int dy = 0; dy < 2 && alongZ; ++dy) { // z: rows z - 1 and z + 2
        const I below = gather(dy * sy - sz, along[2]), above = gather(dy * sy + 2 * sz, along[2]);
        const I& z0 = cell.rows[dy];
        const I& z1 = cell.rows[dy + 2];
        q[2][2 * dy] = difference(low16(z1), low16(below));
        q[2][2 * dy + 1] = difference(high16(z1), high16(below));
        q[2][2 * dy + 4] = difference(low16(above), low16(z0));
        q[2][2 * dy + 5] = difference(high16(above), high16(z0));
    }
    const bool computed[3] = {any(along[0]), alongY, alongZ};
    for (int a = 0; a < 3; ++a) {
        if (!computed[a]) {
            g[a] = L::f(0.0f);
            continue;
        }
        const F c00 = lerp<L>(q[a][0], q[a][1], fx), c10 = lerp<L>(q[a][2], q[a][3], fx);
        const F c01 = lerp<L>(q[a][4], q[a][5], fx), c11 = lerp<L>(q[a][6], q[a][7], fx);
        const F c0 = lerp<L>(c00, c10, fy), c1 = lerp<L>(c01, c11, fy);
        g[a] = lerp<L>(c0, c1, fz);
    }
}

// The trilinear value at index positions (x, y, z) inside the volume: cell,
// fractions, four voxel-pair reads.
template <class L>
typename L::F valueAt(const Packet<L>& p, typename L::M lanes, typename L::F x, typename L::F y,
                      typename L::F z) {
    typename Packet<L>::Sample s;
    s.px = x;
    s.py = y;
    s.pz = z;
    s.cx = min(truncate(x), p.cellMax[0]);
    s.cy = min(truncate(y), p.cellMax[1]);
    s.cz = min(truncate(z), p.cellMax[2]);
    s.rows.base = p.voxelIndex(s.cx, s.cy, s.cz);
    p.readRows(s.rows, s.cx, lanes, false);
    return p.interpolate(s);
}

// Component a next to a face: the field's difference one voxel either side
// along a, clamped into the volume, over the span.
template <class L>
typename L::F fieldComponent(const Packet<L>& p, typename L::M lanes, const typename L::F at[3],
                             int a) {
    using F = typename L::F;
    const F zero = L::f(0.0f), one = L::f(1.0f);
    F hi[3] = {at[0], at[1], at[2]}, lo[3] = {at[0], at[1], at[2]};
    hi[a] = min(at[a] + one, p.upper[a]);
    lo[a] = max(at[a] - one, zero);
    const F span = hi[a] - lo[a];
    const auto spanned = gt(span, zero);
    const F difference =
        valueAt(p, lanes, hi[0], hi[1], hi[2]) - valueAt(p, lanes, lo[0], lo[1], lo[2]);
    return keep(spanned, difference / select(spanned, span, one));
}

// cosine^power: a whole power by squaring (raiseWhole's multiplies), else
// from the table with linear interpolation.
template <class L> typename L::F specularHighlight(const MarchShading& m, typename L::F cosine) {
    using F = typename L::F;
    if (const int n = m.wholePower) {
        int bit = 31 - __builtin_clz(unsigned(n));
        F r = cosine;
        while (--bit >= 0) {
            r = r * r;
            if (n & (1 << bit))
                r = r * cosine;
        }
        return r;
    }
    const F u = cosine * L::f(float(MarchShading::PowerSteps));
    const auto i = min(truncate(u), L::i(MarchShading::PowerSteps - 1));
    const F p0 = gatherFloats(m.power.data(), i), p1 = gatherFloats(m.power.data() + 1, i);
    return p0 + (u - toF(i)) * (p1 - p0);
}

// The shading terms from a gradient in stored units per index step.
template <class L> Shade<L> shadeTerms(const MarchShading& m, typename L::F g[3]) {
    using F = typename L::F;
    for (int a = 0; a < 3; ++a)
        g[a] = g[a] * L::f(m.inverseSpacing[a]);
    const F zero = L::f(0.0f), one = L::f(1.0f);
    const F magnitude = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    const F ramp = min(magnitude * L::f(m.inverseFlat), one);
    const F lit = abs(g[0] * L::f(m.light[0]) + g[1] * L::f(m.light[1]) + g[2] * L::f(m.light[2]));
    const auto positive = gt(magnitude, zero);
    const F cosine = keep(positive, min(lit / select(positive, magnitude, one), one));
    const F highlight = specularHighlight<L>(m, cosine);
    Shade<L> out{one, zero, one};
    if (m.lit) {
        out.diffuse = L::f(m.ambient) + L::f(m.diffuse) * (ramp * cosine + (one - ramp));
        out.specular = L::f(m.specular) * ramp * highlight;
    }
    if (m.opacityByGradient) {
        const F v = min(magnitude * L::f(m.opacityScale), L::f(float(MarchShading::OpacitySteps)));
        const auto j = min(truncate(v), L::i(MarchShading::OpacitySteps - 1));
        const F t0 = gatherFloats(m.opacity.data(), j), t1 = gatherFloats(m.opacity.data() + 1, j);
        out.opacity = t0 + (v - toF(j)) * (t1 - t0);
    }
    return out;
}

// The gradient at the lanes of `lanes` of sample s, in stored units per
// index step, its form chosen axis by axis and lane by lane.
template <class L>
void gradient(const Packet<L>& p, typename L::M lanes, const typename Packet<L>::Sample& s,
              typename L::F g[3]) {
    using F = typename L::F;
    using M = typename L::M;
    const MarchContext& c = p.c;
    const M along[3] = {insideAlong<L>(s.cx, c.n[0]) & lanes, insideAlong<L>(s.cy, c.n[1]) & lanes,
                        insideAlong<L>(s.cz, c.n[2]) & lanes};
    cellComponents<L>(p, along, s.rows, s.fx, s.fy, s.fz, g);
    const F at[3] = {toF(s.cx) + s.fx, toF(s.cy) + s.fy, toF(s.cz) + s.fz};
    for (int a = 0; a < 3; ++a) {
        const M face = andNot(along[a], lanes);
        if (any(face))
            g[a] = select(face, fieldComponent(p, face, at, a), g[a]);
    }
}

// The shading terms of the visible lanes of sample s (its rows read for a
// gradient). False when no lane is visible.
template <class L>
bool shadeVisible(const Packet<L>& p, typename L::M visible, const typename Packet<L>::Sample& s,
                  Shade<L>& shade) {
    if (none(visible))
        return false;
    typename L::F g[3];
    gradient(p, visible, s, g);
    shade = shadeTerms<L>(*p.c.shading, g);
    return true;
}

// A post-classified sample's shading: colour = min(colour * diffuse +
// specular, 1), opacity times the gradient-opacity factor, for the visible lanes.
template <class L>
void shadeLanes(const Packet<L>& p, typename L::M visible, const typename Packet<L>::Sample& s,
                typename L::F& red, typename L::F& green, typename L::F& blue,
                typename L::F& alpha) {
    Shade<L> shade;
    if (!shadeVisible(p, visible, s, shade))
        return;
    const typename L::F one = L::f(1.0f);
    alpha = select(visible, alpha * shade.opacity, alpha);
    red = min(red * shade.diffuse + shade.specular, one);
    green = min(green * shade.diffuse + shade.specular, one);
    blue = min(blue * shade.diffuse + shade.specular, one);
}

} // namespace fovea::march
