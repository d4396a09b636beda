#pragma once

#include <QObject>

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>

namespace fovea {

// One job at a time on the global QThreadPool, its end reported on the
// owner's thread. The work and its results cross threads through a
// std::mutex of this class (not only through Qt's queues), so that
// ThreadSanitizer sees every hand-off. `work` runs on the pool and must not
// throw (the callers turn exceptions into results); `done` runs on the
// owner's thread after `work`, unless the owner is gone.
class PoolHandOff {
  public:
    explicit PoolHandOff(QObject* owner) : m_owner(owner), m_shared(std::make_shared<Shared>()) {}
    ~PoolHandOff() { wait(); }
    PoolHandOff(const PoolHandOff&) = delete;
    PoolHandOff& operator=(const PoolHandOff&) = delete;

    // Waits for the job before (its `done` still comes, queued).
    void start(std::function<void()> work, std::function<void()> done);
    bool running() const;
    // Blocks until the job's work has ended.
    void wait();

  private:
    struct Shared {
        mutable std::mutex mutex;
        std::condition_variable ended;
        bool running = false;
        std::function<void()> work;
    };
    QObject* m_owner;
    std::shared_ptr<Shared> m_shared;
};

} // namespace fovea
