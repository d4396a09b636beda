#include "PoolHandOff.h"

#include <QMetaObject>

namespace fovea {

PoolHandOff::~PoolHandOff() {
    {
        const std::lock_guard lock(m_mutex);
        m_stop = true;
    }
    m_wake.notify_all();
    if (m_worker.joinable())
        m_worker.join(); // after the job in flight, if any
}

void PoolHandOff::start(std::function<void()> work, std::function<void()> done) {
    wait();
    {
        const std::lock_guard lock(m_mutex);
        m_work = std::move(work);
        m_done = std::move(done);
        m_running = true;
        m_finished = false;
        if (!m_worker.joinable())
            m_worker = std::thread([this] { serve(); });
    }
    m_wake.notify_all();
}

void PoolHandOff::serve() {
    std::unique_lock lock(m_mutex);
    for (;;) {
        m_wake.wait(lock, [this] { return m_stop || (m_running && m_work); });
        if (m_stop && !m_work)
            return;
        std::function<void()> job = std::move(m_work);
        m_work = nullptr;
        lock.unlock();
        job();
        lock.lock();
        m_running = false;
        m_finished = true;
        // By name and without data: nothing crosses but the wake-up.
        QMetaObject::invokeMethod(this, "deliver", Qt::QueuedConnection);
        m_ended.notify_all();
    }
}

void PoolHandOff::deliver() {
    std::function<void()> done;
    {
        const std::lock_guard lock(m_mutex); // the work's writes happen before `done`
        if (!m_finished)
            return; // a newer job started since: its own delivery comes
        m_finished = false;
        done = std::move(m_done);
        m_done = nullptr;
    }
    if (done)
        done();
}

void PoolHandOff::wait() {
    std::unique_lock lock(m_mutex);
    m_ended.wait(lock, [this] { return !m_running; });
}

} // namespace fovea
