#pragma once

#include <QObject>

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace fovea {

// One job at a time on a worker thread of its own, its end reported on the
// owner's (GUI) thread. Every hand-off is visible to ThreadSanitizer: the
// job and its results cross through this class's std::mutex and
// std::condition_variable, never through a functor that Qt copies between
// threads (Qt is not instrumented, so such a copy looks unordered); the end
// is signalled with a queued call by name that carries no data. `work` runs
// on the worker and must not throw (callers turn exceptions into results);
// `done` runs on the owner's thread after `work`, unless this is destroyed
// first. The CPU pass's rows still run on the render pool (ParallelRows).
class PoolHandOff : public QObject {
    Q_OBJECT
  public:
    explicit PoolHandOff(QObject* parent = nullptr) : QObject(parent) {}
    ~PoolHandOff() override;

    // Waits for the job before (its `done` is then dropped if still queued).
    void start(std::function<void()> work, std::function<void()> done);
    // Blocks until the job's work has ended.
    void wait();

  private:
    Q_INVOKABLE void deliver();
    void serve();

    mutable std::mutex m_mutex;
    std::condition_variable m_wake, m_ended;
    std::function<void()> m_work, m_done;
    bool m_running = false, m_finished = false, m_stop = false;
    std::thread m_worker;
};

} // namespace fovea
