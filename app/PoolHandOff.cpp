#include "PoolHandOff.h"

#include <QMetaObject>
#include <QThreadPool>

namespace fovea {

void PoolHandOff::start(std::function<void()> work, std::function<void()> done) {
    wait();
    {
        const std::lock_guard lock(m_shared->mutex);
        m_shared->work = std::move(work);
        m_shared->running = true;
    }
    std::shared_ptr<Shared> shared = m_shared;
    QObject* owner = m_owner;
    QThreadPool::globalInstance()->start([shared, owner, done = std::move(done)]() mutable {
        std::function<void()> job;
        {
            const std::lock_guard lock(shared->mutex);
            job = std::move(shared->work);
        }
        job();
        const std::lock_guard lock(shared->mutex);
        // Posted before `running` drops, so an owner that waits for the job
        // in its destructor is still alive here; its posted events die with it.
        QMetaObject::invokeMethod(
            owner,
            [shared, done = std::move(done)] {
                { const std::lock_guard acquire(shared->mutex); } // the work's writes happen before `done`
                done();
            },
            Qt::QueuedConnection);
        shared->running = false;
        shared->ended.notify_all();
    });
}

bool PoolHandOff::running() const {
    const std::lock_guard lock(m_shared->mutex);
    return m_shared->running;
}

void PoolHandOff::wait() {
    std::unique_lock lock(m_shared->mutex);
    m_shared->ended.wait(lock, [this] { return !m_shared->running; });
}

} // namespace fovea
