// What this machine can do for the march, measured the way the march reads:
// the throughput of 16-bit voxel-pair gathers (8 lanes on AVX2, 16 on
// AVX-512) from a volume the size of vhf, with indices spread over the whole
// volume (every read a cache miss) and within a 64 KiB window (every read a
// cache hit, as along a ray's cells), and the sequential read bandwidth of
// the same volume. One thread (a core's figure). A sample's value takes four
// pair reads, so lanes/s / 4 bounds the samples per second per core that
// the march can reach from its voxel reads alone; the README's roofline
// table sets each bench scene's Msamples/s/core (the cpu suite) against it.
//   bench_roofline [--voxels N] [--seconds S]
#include <QCommandLineParser>
#include <QCoreApplication>
#include <QElapsedTimer>

#include <immintrin.h>

#include <cstdint>
#include <cstdio>
#include <vector>

namespace {

// xorshift64*: indices that no prefetcher predicts.
std::vector<int32_t> randomIndices(size_t count, int64_t range) {
    std::vector<int32_t> out(count);
    uint64_t x = 0x9E3779B97F4A7C15ull;
    for (int32_t& v : out) {
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        v = int32_t((x * 0x2545F4914F6CDD1Dull >> 11) % uint64_t(range));
    }
    return out;
}

struct Rate {
    double perSecond = 0;
};

// Where every round's result goes, so that no round is dead code.
volatile double sink = 0;

template <class Body>
Rate timed(double seconds, int64_t perRound, Body&& body) {
    QElapsedTimer timer;
    timer.start();
    int64_t rounds = 0;
    while (timer.nsecsElapsed() < int64_t(seconds * 1e9)) {
        sink = sink + body();
        ++rounds;
        asm volatile("" : : : "memory"); // each round reads the memory again
    }
    return {double(rounds) * double(perRound) / (double(timer.nsecsElapsed()) / 1e9)};
}

__attribute__((target("avx2"))) double gatherAvx2(const int16_t* voxels, const std::vector<int32_t>& index) {
    __m256i sum = _mm256_setzero_si256();
    const int* base = reinterpret_cast<const int*>(voxels);
    for (size_t i = 0; i + 8 <= index.size(); i += 8) {
        const __m256i at = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(&index[i]));
        sum = _mm256_add_epi32(sum, _mm256_i32gather_epi32(base, at, 2));
    }
    alignas(32) int32_t lanes[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), sum);
    return double(lanes[0]);
}

// Unoptimised, GCC's gather intrinsics are macros that cast the mask to a
// signed type; GCC 12's AVX-512 headers start some intrinsics from an
// undefined register, which it reports as uninitialised.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
__attribute__((target("avx512f"))) double gatherAvx512(const int16_t* voxels, const std::vector<int32_t>& index) {
    __m512i sum = _mm512_setzero_si512();
    for (size_t i = 0; i + 16 <= index.size(); i += 16) {
        const __m512i at = _mm512_loadu_si512(&index[i]);
        sum = _mm512_add_epi32(sum, _mm512_i32gather_epi32(at, voxels, 2));
    }
    return double(_mm512_reduce_add_epi32(sum));
}
#pragma GCC diagnostic pop

__attribute__((target("avx2"), noinline)) double readAll(const int16_t* voxels, int64_t count) {
    __m256i sum = _mm256_setzero_si256();
    for (int64_t i = 0; i + 16 <= count; i += 16)
        sum = _mm256_xor_si256(sum, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(voxels + i)));
    alignas(32) int16_t lanes[16];
    _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), sum);
    double all = 0;
    for (int16_t v : lanes)
        all += v;
    return all;
}

} // namespace

int main(int argc, char** argv) {
    QCoreApplication app(argc, argv);
    QCommandLineParser parser;
    parser.setApplicationDescription("Gather throughput and read bandwidth, one core");
    parser.addHelpOption();
    parser.addOptions({{"voxels", "Volume size in voxels (default: vhf's 512 x 512 x 1734).", "N", "454557696"},
                       {"seconds", "Time per measurement.", "S", "2"}});
    parser.process(app);
    const int64_t voxels = parser.value("voxels").toLongLong();
    const double seconds = parser.value("seconds").toDouble();
    if (voxels < (int64_t(1) << 16) || voxels >= (int64_t(1) << 31) || !(seconds > 0)) {
        std::fprintf(stderr, "--voxels must be 65536 .. 2^31 - 1 and --seconds above 0\n");
        return 1;
    }
    std::vector<int16_t> volume(size_t(voxels) + 2);
    for (size_t i = 0; i < volume.size(); ++i)
        volume[i] = int16_t(i * 2654435761u >> 20);
    // The volume escapes, so that the barrier between rounds may change it
    // and every round reads it again.
    asm volatile("" : : "r"(volume.data()) : "memory");
    const size_t count = size_t(1) << 22; // 16 MiB of indices, cycled
    const std::vector<int32_t> far = randomIndices(count, voxels - 1);
    const std::vector<int32_t> near = randomIndices(count, 32768 - 1); // a 64 KiB window
    std::printf("volume: %lld voxels (%.0f MiB), one thread\n", static_cast<long long>(voxels),
                double(voxels) * 2 / (1 << 20));
    const Rate bandwidth = timed(seconds, voxels * 2, [&] { return readAll(volume.data(), voxels); });
    std::printf("sequential read: %.1f GB/s\n", bandwidth.perSecond / 1e9);
    std::printf("%-8s %-22s %14s %22s\n", "lanes", "indices", "Mlanes/s", "Msamples/s bound (/4)");
    auto report = [&](const char* kernel, const char* where, double lanesPerSecond) {
        std::printf("%-8s %-22s %14.1f %22.1f\n", kernel, where, lanesPerSecond / 1e6, lanesPerSecond / 4e6);
    };
    if (__builtin_cpu_supports("avx2")) {
        report("avx2", "whole volume (misses)", timed(seconds, int64_t(count), [&] { return gatherAvx2(volume.data(), far); }).perSecond);
        report("avx2", "64 KiB window (hits)", timed(seconds, int64_t(count), [&] { return gatherAvx2(volume.data(), near); }).perSecond);
    }
    if (__builtin_cpu_supports("avx512f")) {
        report("avx512", "whole volume (misses)", timed(seconds, int64_t(count), [&] { return gatherAvx512(volume.data(), far); }).perSecond);
        report("avx512", "64 KiB window (hits)", timed(seconds, int64_t(count), [&] { return gatherAvx512(volume.data(), near); }).perSecond);
    }
    return 0;
}
