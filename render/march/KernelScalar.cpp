// The march on one lane: marchScalar, the shading model's entry points the
// tests call, and the dispatch to the wide kernels.
#include "march/Kernels.h"
#include "march/ScalarLanes.h"
#include "march/SegmentMarch.h"

namespace fovea {

using ScalarLanes = lanes_scalar::Lanes;

Rgba marchScalar(const MarchContext& c, const IndexRay& ray, MarchCounters& counters) {
    Rgba out;
    march::marchRays<ScalarLanes>(c, &ray, &out, counters);
    return out;
}

void marchPacket(MarchKernel kernel, const MarchContext& c, const IndexRay* rays, Rgba* out,
                 MarchCounters& counters) {
    switch (kernel) {
    case MarchKernel::Avx512:
        return kernels::marchAvx512(c, rays, out, counters);
    case MarchKernel::Avx2:
        return kernels::marchAvx2(c, rays, out, counters);
    case MarchKernel::Scalar:
        out[0] = marchScalar(c, rays[0], counters);
        return;
    }
}

namespace {

// A one-lane packet at (cell, f), its rows read for a gradient.
struct OneSample {
    IndexRay ray{};
    march::Packet<ScalarLanes> packet;
    march::Packet<ScalarLanes>::Sample sample;
    OneSample(const MarchContext& c, const int64_t cell[3], const float f[3]) : packet(c, &ray) {
        sample.cx = {cell[0]};
        sample.cy = {cell[1]};
        sample.cz = {cell[2]};
        sample.fx = {f[0]};
        sample.fy = {f[1]};
        sample.fz = {f[2]};
        sample.rows.base = packet.voxelIndex(sample.cx, sample.cy, sample.cz);
        packet.readRows(sample.rows, sample.cx, ScalarLanes::all(), true);
    }
};

} // namespace

void shadingGradient(const MarchContext& c, const int64_t cell[3], const float f[3], float g[3]) {
    const OneSample one(c, cell, f);
    lanes_scalar::F lanes[3];
    march::gradient(one.packet, ScalarLanes::all(), one.sample, lanes);
    for (int a = 0; a < 3; ++a)
        g[a] = lanes[a].v;
}

SampleShade shadeSample(const MarchContext& c, const int64_t cell[3], const float f[3]) {
    const OneSample one(c, cell, f);
    lanes_scalar::F g[3];
    march::gradient(one.packet, ScalarLanes::all(), one.sample, g);
    const march::Shade<ScalarLanes> shade = march::shadeTerms<ScalarLanes>(*c.shading, g);
    return {shade.diffuse.v, shade.specular.v, shade.opacity.v};
}

} // namespace fovea
