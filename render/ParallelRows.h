#pragma once

#include <atomic>
#include <functional>

namespace fovea {

// Runs rowFn(row) for every row in [0, rowCount) on `threadCount` threads of
// the render thread pool, rows interleaved as in Gallo & Placitelli: thread t
// takes row bands t, t+T, t+2T, ... of `rowsPerBand` rows each (1: single
// rows, the paper's scheme). The calling thread takes a share itself, so it
// is safe to call from a pool thread. Stops early when *cancel becomes true.
// An exception thrown by rowFn stops every stripe and is rethrown here, on
// the calling thread, once all have stopped.
// threadCount <= 0 means one thread per core. Contract relied on by callers
// that keep per-stripe scratch: row r belongs to stripe (r / rowsPerBand) % T
// (T = min(threadCount, number of bands)), and a stripe's rows never run
// concurrently with each other.
void runInterleavedRows(int rowCount, int threadCount, const std::function<void(int row)>& rowFn,
                        const std::atomic<bool>* cancel = nullptr, int rowsPerBand = 1);

int idealRenderThreads();

} // namespace fovea
