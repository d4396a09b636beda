#include "Phantom.h"


#include "ParallelRows.h"

#include <algorithm>
#include <zlib.h>
#include <cmath>
#include <vector>

namespace fovea {
namespace {

// Anatomy in millimetres relative to the centre of the volume, or in fractions
// of the field of view where DESIGN.md gives fractions (the body ellipse).
constexpr double BodySemiX = 0.45; // of the field width: the body fills 90 %
constexpr double BodySemiY = 0.35; // of the field height: 70 %
constexpr double FatRimMm = 10.0;
constexpr double SpineRadiusMm = 18.0;
constexpr double CorticalShellMm = 3.0;
constexpr double DiscPeriodMm = 30.0;
constexpr double DiscHeightMm = 6.0;
constexpr double AortaRadiusMm = 12.0;
constexpr double RibPeriodMm = 25.0;
constexpr double RibHeightMm = 10.0;
constexpr double RibThicknessMm = 3.0;
constexpr double RenalArteryRadiusMm = 1.5; // 3 mm wide
constexpr double KidneySemiMm[3] = {28.0, 24.0, 50.0};
constexpr double KidneyCortexMm = 7.0;

struct Anatomy {
    Vec3 extent; // mm spanned by the voxel centres
    double bodyA, bodyB;
    Vec3 spine, aorta;
    double thoraxZ;    // lungs and ribs above this z
    Vec3 kidney[2];    // centres
    double lungSemi[2], lungCentreX, lungCentreY, lungZMid, lungZHalf;

    explicit Anatomy(Vec3 e) : extent(e) {
        bodyA = BodySemiX * e.x;
        bodyB = BodySemiY * e.y;
        spine = {0.0, 0.62 * bodyB, 0.0};
        aorta = {0.25 * SpineRadiusMm, spine.y - SpineRadiusMm - AortaRadiusMm - 6.0, 0.0};
        thoraxZ = 0.0;
        const double kidneyZ = -0.25 * e.z;
        kidney[0] = {-0.48 * bodyA, 0.45 * bodyB, kidneyZ};
        kidney[1] = {+0.48 * bodyA, 0.45 * bodyB, kidneyZ};
        lungSemi[0] = 0.30 * bodyA;
        lungSemi[1] = 0.55 * bodyB;
        lungCentreX = 0.47 * bodyA;
        lungCentreY = -0.05 * bodyB;
        lungZMid = 0.25 * e.z;
        lungZHalf = 0.26 * e.z;
    }
};

double sq(double v) { return v * v; }

bool inKidney(const Anatomy& a, Vec3 p, int side, double shrinkMm) {
    const Vec3 c = a.kidney[side];
    return sq((p.x - c.x) / (KidneySemiMm[0] - shrinkMm)) +
               sq((p.y - c.y) / (KidneySemiMm[1] - shrinkMm)) +
               sq((p.z - c.z) / (KidneySemiMm[2] - shrinkMm)) <=
           1.0;
}

// Distance from p to the segment from a to b in the axial plane of b.
double renalArteryDistance(const Anatomy& a, Vec3 p, int side) {
    const Vec3 from{a.aorta.x, a.aorta.y, a.kidney[side].z};
    const Vec3 to = a.kidney[side];
    const Vec3 d = to - from;
    const double t = std::clamp(dot(p - from, d) / dot(d, d), 0.0, 1.0);
    return norm(p - (from + t * d));
}

int tissueAt(const Anatomy& a, Vec3 p) {
    namespace hu = phantom_hu;
    const double r = std::sqrt(sq(p.x / a.bodyA) + sq(p.y / a.bodyB));
    if (r > 1.0)
        return hu::Air;
    const double rimInner = 1.0 - FatRimMm / a.bodyB;
    int tissue = r > rimInner ? hu::Fat : hu::SoftTissue;

    if (p.z > a.thoraxZ) {
        const double zf = (p.z - a.lungZMid) / a.lungZHalf;
        const double dome = std::sqrt(std::max(0.0, 1.0 - zf * zf));
        for (double side : {-1.0, 1.0}) {
            if (dome > 0 && sq((p.x - side * a.lungCentreX) / (a.lungSemi[0] * dome)) +
                                    sq((p.y - a.lungCentreY) / (a.lungSemi[1] * dome)) <=
                                1.0)
                tissue = hu::Lung;
        }
        const double ribR = rimInner - 1.5 / a.bodyB;
        const bool ribBand = std::fmod(p.z + 1000.0 * RibPeriodMm, RibPeriodMm) < RibHeightMm;
        const bool sternumGap = p.y < 0 && std::abs(p.x) < 0.15 * a.bodyA;
        if (ribBand && !sternumGap && r <= ribR && r > ribR - RibThicknessMm / a.bodyB)
            tissue = hu::Rib;
    }

    for (int side = 0; side < 2; ++side) {
        if (inKidney(a, p, side, KidneyCortexMm))
            tissue = hu::KidneyMedulla;
        else if (inKidney(a, p, side, 0.0))
            tissue = hu::KidneyCortex;
    }

    // sqrt, not hypot: millimetre values never overflow, and hypot is slow.
    const double spineR = std::sqrt(sq(p.x - a.spine.x) + sq(p.y - a.spine.y));
    if (spineR <= SpineRadiusMm) {
        const bool disc = std::fmod(p.z + 1000.0 * DiscPeriodMm, DiscPeriodMm) < DiscHeightMm;
        if (disc)
            tissue = hu::Disc;
        else
            tissue = spineR > SpineRadiusMm - CorticalShellMm ? hu::Cortical : hu::Trabecular;
    }

    if (sq(p.x - a.aorta.x) + sq(p.y - a.aorta.y) <= sq(AortaRadiusMm))
        tissue = hu::Contrast;
    for (int side = 0; side < 2; ++side)
        if (std::abs(p.z - a.kidney[side].z) <= RenalArteryRadiusMm &&
            renalArteryDistance(a, p, side) <= RenalArteryRadiusMm)
            tissue = hu::Contrast;
    return tissue;
}

uint64_t splitmix64(uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

// Approximately normal noise (Irwin-Hall of four uniforms), deterministic per voxel.
double noiseAt(uint64_t index) {
    const uint64_t h = splitmix64(index);
    double sum = 0;
    for (int i = 0; i < 4; ++i)
        sum += double((h >> (16 * i)) & 0xffff) / 65535.0;
    constexpr double IrwinHallSigma = 0.57735026918962576; // sqrt(4/12)
    return (sum - 2.0) * (phantom_hu::NoiseSigma / IrwinHallSigma);
}

} // namespace

PhantomSpec phantomSpec(PhantomSize size) {
    switch (size) {
    case PhantomSize::Tiny: {
        // The cenovix field of view sampled by 64 voxels per axis.
        const double xy = 511 * 0.5625 / 63.0, z = 360 * 0.5625 / 63.0;
        return {{64, 64, 64}, {xy, xy, z}};
    }
    case PhantomSize::Cenovix:
        return {{512, 512, 361}, {0.5625, 0.5625, 0.5625}};
    case PhantomSize::Vhf:
        return {{512, 512, 1734}, {1.0, 1.0, 1.0}};
    case PhantomSize::Giant:
        return {{2048, 2048, 4096}, {0.25, 0.25, 0.25}};
    }
    return {};
}

std::optional<PhantomSize> phantomSizeFromName(std::string_view name) {
    if (name == "tiny")
        return PhantomSize::Tiny;
    if (name == "cenovix")
        return PhantomSize::Cenovix;
    if (name == "vhf")
        return PhantomSize::Vhf;
    if (name == "giant")
        return PhantomSize::Giant;
    return std::nullopt;
}

std::string phantomName(PhantomSize size) {
    switch (size) {
    case PhantomSize::Tiny:
        return "tiny";
    case PhantomSize::Cenovix:
        return "cenovix";
    case PhantomSize::Vhf:
        return "vhf";
    case PhantomSize::Giant:
        return "giant";
    }
    return {};
}

int phantomTissueAt(Vec3 p, Vec3 extent) { return tissueAt(Anatomy(extent), p); }

VolumeGeometry phantomGeometry(PhantomSize size) {
    const PhantomSpec spec = phantomSpec(size);
    VolumeGeometry g;
    g.dims = spec.dims;
    g.spacing = spec.spacing;
    const Dims d = spec.dims;
    const Vec3 extent{double(d.x - 1) * spec.spacing.x, double(d.y - 1) * spec.spacing.y,
                      double(d.z - 1) * spec.spacing.z};
    g.origin = -0.5 * extent;
    return g;
}

bool makePhantomSlices(PhantomSize size, int64_t z0, int64_t count, int16_t* out, const std::atomic<bool>* cancel) {
    const VolumeGeometry g = phantomGeometry(size);
    const Dims d = g.dims;
    const Anatomy anatomy(-2.0 * g.origin);
    const VoxelGrid grid(d);
    runInterleavedRows(
        int(count), 0,
        [&](int slice) {
            const int64_t k = z0 + slice;
            int16_t* voxels = out + int64_t(slice) * d.x * d.y;
            for (int64_t j = 0; j < d.y; ++j) {
                for (int64_t i = 0; i < d.x; ++i) {
                    const Vec3 p = g.origin + Vec3{double(i) * g.spacing.x, double(j) * g.spacing.y,
                                                   double(k) * g.spacing.z};
                    const double hu = tissueAt(anatomy, p) + noiseAt(uint64_t(grid.index(i, j, k)));
                    voxels[j * d.x + i] = int16_t(std::clamp(std::floor(hu + 0.5), -32768.0, 32767.0));
                }
            }
        },
        cancel);
    return !(cancel && cancel->load());
}

std::string phantomIdentity(PhantomSize size) {
    const VolumeGeometry g = phantomGeometry(size);
    std::vector<int16_t> slice(size_t(g.dims.x * g.dims.y));
    makePhantomSlices(size, g.dims.z / 2, 1, slice.data());
    const uLong crc = crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(slice.data()),
                            uInt(slice.size() * sizeof(int16_t)));
    return "phantom:" + phantomName(size) + " middle slice crc " + std::to_string(crc);
}

Volume makePhantom(PhantomSize size, const std::atomic<bool>* cancel, CacheUse* use,
                   const SliceProgress& progress) {
    const VolumeGeometry g = phantomGeometry(size);
    if (cancel && cancel->load())
        return {};
    const bool cached = voxelsGoToDisk(VoxelGrid(g.dims).voxelCount());
    CachedVolume storage(cached ? phantomIdentity(size) : std::string(), g, cancel, progress);
    if (use)
        *use = storage.use();
    if (storage.reused())
        return storage.finish({});
    Volume& volume = storage.volume();
    // On disk, a slab at a time, each let go of once written: the process
    // never holds more than a slab of a volume beyond its memory budget.
    const int64_t slab = volume.onDisk() ? Volume::ReleaseSlabSlices : g.dims.z;
    for (int64_t z = 0; z < g.dims.z; z += slab) {
        const int64_t count = std::min(slab, g.dims.z - z);
        if (!makePhantomSlices(size, z, count, volume.data() + z * g.dims.x * g.dims.y, cancel))
            return {};
        volume.releaseResidentPages(z, z + count);
        if (progress)
            progress(z + count, g.dims.z);
    }
    return storage.finish({});
}

} // namespace fovea
