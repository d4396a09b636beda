#include "ParallelRows.h"

#include <QRunnable>
#include <QSemaphore>
#include <QThread>
#include <QThreadPool>

#include <algorithm>
#include <memory>
#include <vector>

namespace fovea {
namespace {

QThreadPool& renderPool() {
    static QThreadPool pool;
    static const bool configured = [] {
        pool.setMaxThreadCount(std::max(1, QThread::idealThreadCount()));
        pool.setObjectName("fovea-render");
        return true;
    }();
    (void)configured;
    return pool;
}

class StripeTask : public QRunnable {
  public:
    StripeTask(int first, int stride, int band, int rowCount, const std::function<void(int)>& fn,
               const std::atomic<bool>* cancel, QSemaphore& done)
        : m_first(first), m_stride(stride), m_band(band), m_rowCount(rowCount), m_fn(fn),
          m_cancel(cancel), m_done(done) {
        setAutoDelete(false);
    }
    void run() override {
        for (int bandStart = m_first * m_band; bandStart < m_rowCount; bandStart += m_stride * m_band) {
            for (int row = bandStart; row < std::min(bandStart + m_band, m_rowCount); ++row) {
                if (m_cancel && m_cancel->load(std::memory_order_relaxed))
                    break;
                m_fn(row);
            }
        }
        m_done.release();
    }

  private:
    int m_first, m_stride, m_band, m_rowCount;
    const std::function<void(int)>& m_fn;
    const std::atomic<bool>* m_cancel;
    QSemaphore& m_done;
};

} // namespace

int idealRenderThreads() { return std::max(1, QThread::idealThreadCount()); }

void runInterleavedRows(int rowCount, int threadCount, const std::function<void(int row)>& rowFn,
                        const std::atomic<bool>* cancel, int rowsPerBand) {
    rowsPerBand = std::max(rowsPerBand, 1);
    if (rowCount <= 0)
        return;
    if (threadCount <= 0)
        threadCount = idealRenderThreads();
    threadCount = std::min(threadCount, (rowCount + rowsPerBand - 1) / rowsPerBand);

    QSemaphore done;
    std::vector<std::unique_ptr<StripeTask>> tasks;
    tasks.reserve(size_t(threadCount));
    for (int t = 0; t < threadCount; ++t)
        tasks.push_back(std::make_unique<StripeTask>(t, threadCount, rowsPerBand, rowCount, rowFn, cancel, done));

    QThreadPool& pool = renderPool();
    if (pool.maxThreadCount() < threadCount)
        pool.setMaxThreadCount(threadCount);
    for (int t = 1; t < threadCount; ++t)
        pool.start(tasks[size_t(t)].get());
    tasks[0]->run();
    // Stripes the pool has not started yet run here rather than wait in the queue.
    for (int t = 1; t < threadCount; ++t)
        if (pool.tryTake(tasks[size_t(t)].get()))
            tasks[size_t(t)]->run();
    done.acquire(threadCount);
}

} // namespace fovea
