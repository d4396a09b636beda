#include "ParallelRows.h"

#include <QRunnable>
#include <QThread>
#include <QThreadPool>

#include <algorithm>
#include <exception>
#include <latch>
#include <memory>
#include <mutex>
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

// The first exception any stripe throws, carried back to the calling
// thread: none escapes a pool thread (Qt would terminate the program), and
// the other stripes stop at their next row.
class FirstError {
  public:
    void capture() {
        std::lock_guard lock(m_mutex);
        if (!m_error)
            m_error = std::current_exception();
        m_failed.store(true, std::memory_order_relaxed);
    }
    bool failed() const { return m_failed.load(std::memory_order_relaxed); }
    void rethrow() const {
        if (m_error)
            std::rethrow_exception(m_error);
    }

  private:
    std::mutex m_mutex;
    std::exception_ptr m_error;
    std::atomic<bool> m_failed{false};
};

class StripeTask : public QRunnable {
  public:
    StripeTask(int first, int stride, int band, int rowCount, const std::function<void(int)>& fn,
               const std::atomic<bool>* cancel, FirstError& error, std::latch& done)
        : m_first(first), m_stride(stride), m_band(band), m_rowCount(rowCount), m_fn(fn),
          m_cancel(cancel), m_error(error), m_done(done) {
        setAutoDelete(false);
    }
    // Hand-off by std::atomic and std::latch, not by the pool's own locks:
    // both sides then order their memory in code ThreadSanitizer sees (the
    // tsan preset; Qt itself is not instrumented).
    void publish() { m_published.store(true, std::memory_order_release); }
    void run() override {
        if (!m_published.load(std::memory_order_acquire))
            std::terminate(); // cannot happen: every task is published before the pool sees it
        try {
            runRows();
        } catch (...) {
            m_error.capture();
        }
        m_done.count_down();
    }

  private:
    bool stopped() const {
        return m_error.failed() || (m_cancel && m_cancel->load(std::memory_order_relaxed));
    }
    void runRows() {
        for (int bandStart = m_first * m_band; bandStart < m_rowCount; bandStart += m_stride * m_band) {
            for (int row = bandStart; row < std::min(bandStart + m_band, m_rowCount); ++row) {
                if (stopped())
                    return;
                m_fn(row);
            }
        }
    }

    int m_first, m_stride, m_band, m_rowCount;
    const std::function<void(int)>& m_fn;
    const std::atomic<bool>* m_cancel;
    FirstError& m_error;
    std::latch& m_done;
    std::atomic<bool> m_published{false};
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

    std::latch done(threadCount);
    FirstError error;
    std::vector<std::unique_ptr<StripeTask>> tasks;
    tasks.reserve(size_t(threadCount));
    for (int t = 0; t < threadCount; ++t)
        tasks.push_back(
            std::make_unique<StripeTask>(t, threadCount, rowsPerBand, rowCount, rowFn, cancel, error, done));

    QThreadPool& pool = renderPool();
    if (pool.maxThreadCount() < threadCount)
        pool.setMaxThreadCount(threadCount);
    for (const auto& task : tasks)
        task->publish();
    for (int t = 1; t < threadCount; ++t)
        pool.start(tasks[size_t(t)].get());
    tasks[0]->run();
    // Stripes the pool has not started yet run here rather than wait in the queue.
    for (int t = 1; t < threadCount; ++t)
        if (pool.tryTake(tasks[size_t(t)].get()))
            tasks[size_t(t)]->run();
    done.wait();
    error.rethrow();
}

} // namespace fovea
