#include "ContextFilter.h"

#include "ContextVolume.h"
#include "ParallelRows.h"

#include <algorithm>
#include <cmath>

namespace fovea {
namespace {

constexpr double MaximumKernelError = 0.01; // the mass a kernel may leave out
constexpr size_t MaximumKernelHalfWidth = 64;
// Above this variance e^-t I_k(t) leaves double's range (I_k overflows near
// t = 700); the sampled Gaussian is then the same kernel to 1e-3.
constexpr double LargestBesselVariance = 300;

// Half of a symmetric kernel, g[0] the centre, summing to one over -R..R.
std::vector<double> discreteGaussian(double variance) {
    const double cap = 1.0 - MaximumKernelError;
    const bool bessel = variance <= LargestBesselVariance;
    auto coefficient = [&](int k) {
        return bessel ? std::exp(-variance) * std::cyl_bessel_i(double(k), variance)
                      : std::exp(-0.5 * double(k) * double(k) / variance);
    };
    std::vector<double> g{coefficient(0)};
    double sum = g[0];
    const double scale = bessel ? 1.0 : 1.0 / std::sqrt(2.0 * M_PI * variance);
    sum *= scale;
    g[0] *= scale;
    while (sum < cap && g.size() <= MaximumKernelHalfWidth) {
        const double c = coefficient(int(g.size())) * scale;
        if (c <= 0)
            break;
        g.push_back(c);
        sum += 2 * c;
    }
    for (double& c : g)
        c /= sum;
    return g;
}

// The weights of one output sample over inputs [lo, lo + size()).
struct SampleWeights {
    int64_t lo = 0;
    std::vector<double> w;
};

SampleWeights sampleWeights(double position, int64_t n, const std::vector<double>& g) {
    const int64_t radius = int64_t(g.size()) - 1;
    int64_t t0 = int64_t(std::floor(position));
    double f = position - double(t0);
    if (t0 >= n - 1) {
        t0 = n - 1;
        f = 0;
    }
    SampleWeights s;
    s.lo = std::max<int64_t>(0, t0 - radius);
    const int64_t hi = std::min(n - 1, t0 + 1 + radius);
    s.w.assign(size_t(hi - s.lo + 1), 0.0);
    auto add = [&](int64_t centre, double weight) {
        if (weight == 0)
            return;
        for (int64_t k = -radius; k <= radius; ++k) {
            const int64_t j = std::clamp(centre + k, int64_t(0), n - 1); // clamp to edge
            s.w[size_t(j - s.lo)] += weight * g[size_t(std::abs(k))];
        }
    };
    add(t0, 1 - f);
    add(t0 + 1, f);
    return s;
}

// How many output slices are open at once at most (the ring's size).
int64_t mostOpen(const ContextAxisWeights& z, int64_t inputCount) {
    std::vector<int64_t> change(size_t(inputCount) + 1, 0);
    for (int64_t first : z.first) {
        ++change[size_t(first)];
        --change[size_t(first + z.taps)];
    }
    int64_t open = 0, most = 1;
    for (int64_t c : change)
        most = std::max(most, open += c);
    return most;
}

} // namespace

ContextAxisWeights contextAxisWeights(int64_t inputCount, int64_t outputCount) {
    ContextAxisWeights a;
    a.first.resize(size_t(outputCount));
    if (outputCount >= inputCount || outputCount < 2) {
        for (int64_t o = 0; o < outputCount; ++o)
            a.first[size_t(o)] = std::min(o, inputCount - 1);
        a.weights.assign(size_t(outputCount), 1.0f);
        return a;
    }
    const double step = double(inputCount - 1) / double(outputCount - 1);
    const double sigma = 0.5 * step; // half the context spacing, in input voxels
    const std::vector<double> g = discreteGaussian(sigma * sigma);
    std::vector<SampleWeights> samples;
    samples.reserve(size_t(outputCount));
    for (int64_t o = 0; o < outputCount; ++o) {
        samples.push_back(sampleWeights(double(o) * step, inputCount, g));
        a.taps = std::max(a.taps, int(samples.back().w.size()));
    }
    a.weights.assign(size_t(outputCount) * size_t(a.taps), 0.0f);
    for (int64_t o = 0; o < outputCount; ++o) {
        const SampleWeights& s = samples[size_t(o)];
        const int64_t first = std::clamp(s.lo, int64_t(0), inputCount - a.taps);
        a.first[size_t(o)] = first;
        for (size_t t = 0; t < s.w.size(); ++t)
            a.weights[size_t(o) * size_t(a.taps) + size_t(s.lo - first) + t] = float(s.w[t]);
    }
    return a;
}

bool streamContextVolume(const Volume& volume, const ContextScale& scale, const ContextSlabSink& sink,
                         const std::atomic<bool>* cancel, const std::function<void(double)>& progress,
                         int threads, int64_t slabBytes) {
    const Dims n = volume.dims(), m = scale.dims;
    const ContextAxisWeights wx = contextAxisWeights(n.x, m.x), wy = contextAxisWeights(n.y, m.y),
                             wz = contextAxisWeights(n.z, m.z);
    const int64_t sliceOut = m.x * m.y;
    const int64_t ring = mostOpen(wz, n.z);
    const int64_t slabDepth = std::clamp<int64_t>(slabBytes / (sliceOut * 2), 1, m.z);
    MemoryPlan("building the context volume")
        .add(ring * sliceOut, int64_t(sizeof(float)), "open slices")
        .add(slabDepth * sliceOut, int64_t(sizeof(int16_t)), "a slab")
        .add(int64_t(std::max(threads, idealRenderThreads()) + 1) * (n.x + m.x), int64_t(sizeof(float)), "rows")
        .check();
    std::vector<float> open(size_t(ring * sliceOut));
    std::vector<int16_t> slab(size_t(slabDepth * sliceOut));
    auto slot = [&](int64_t k) { return open.data() + (k % ring) * sliceOut; };

    int64_t opened = 0, done = 0, slabStart = 0, reported = 0;
    const int64_t reportEvery = std::max<int64_t>(1, m.z / 64);
    for (int64_t j = 0; j < n.z && done < m.z; ++j) {
        for (; opened < m.z && wz.first[size_t(opened)] <= j; ++opened)
            std::fill_n(slot(opened), sliceOut, 0.0f);
        if (opened == done)
            continue; // no output slice reads this input slice
        const int16_t* input = volume.data() + volume.grid().index(0, 0, j);
        runInterleavedRows(
            int(m.y), threads,
            [&](int oy) {
                thread_local std::vector<float> row, filtered;
                row.assign(size_t(n.x), 0.0f);
                filtered.resize(size_t(m.x));
                for (int t = 0; t < wy.taps; ++t) {
                    const float w = wy.weights[size_t(oy) * size_t(wy.taps) + size_t(t)];
                    const int16_t* in = input + (wy.first[size_t(oy)] + t) * n.x;
                    float* out = row.data();
                    for (int64_t x = 0; x < n.x; ++x)
                        out[x] += w * float(in[x]);
                }
                for (int64_t ox = 0; ox < m.x; ++ox) {
                    const float* w = wx.weights.data() + ox * wx.taps;
                    const float* in = row.data() + wx.first[size_t(ox)];
                    float sum = 0;
                    for (int t = 0; t < wx.taps; ++t)
                        sum += w[t] * in[t];
                    filtered[size_t(ox)] = sum;
                }
                for (int64_t k = done; k < opened; ++k) {
                    const float w = wz.weights[size_t(k * wz.taps + (j - wz.first[size_t(k)]))];
                    float* acc = slot(k) + oy * m.x;
                    for (int64_t ox = 0; ox < m.x; ++ox)
                        acc[ox] += w * filtered[size_t(ox)];
                }
            },
            cancel, 8);
        volume.releaseResidentPages(j, j + 1); // read once: a volume on disk lets go of it
        if (cancel && cancel->load())
            return false;
        for (; done < opened && wz.first[size_t(done)] + wz.taps - 1 <= j; ++done) {
            const float* acc = slot(done);
            int16_t* out = slab.data() + (done - slabStart) * sliceOut;
            for (int64_t i = 0; i < sliceOut; ++i)
                out[i] = int16_t(std::clamp(std::floor(acc[i] + 0.5f), -32768.0f, 32767.0f));
            if (done + 1 - slabStart == slabDepth || done + 1 == m.z) {
                sink(slabStart, done + 1 - slabStart, slab.data());
                slabStart = done + 1;
            }
        }
        if (progress && (done - reported >= reportEvery || (done == m.z && reported < m.z))) {
            reported = done;
            progress(double(done) / double(m.z));
        }
    }
    return done == m.z;
}

} // namespace fovea
