#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <vector>

namespace fovea {

// Slabs of the context volume on their way from the thread that builds them
// to the GL thread that uploads them. With a waker the queue is bounded:
// push() waits while more than the cap is queued, so the build runs at most
// a few slabs ahead of the upload and the context never exists whole in RAM.
// Without one (a caller that builds, then renders on one thread) it holds
// what the build makes until it is taken.
class ContextSlabQueue {
  public:
    struct Slab {
        int64_t z0 = 0, depth = 0;
        std::vector<int16_t> voxels;
    };

    // `wake` is called, on the pushing thread, after every push.
    void setWaker(std::function<void()> wake, int64_t capBytes);
    // False when aborted: the slab is dropped.
    bool push(int64_t z0, int64_t depth, const int16_t* voxels, int64_t count);
    std::vector<Slab> takeAll();
    // Wakes a waiting push and drops every push until reset(): the build is
    // being cancelled while its consumer will not take any more.
    void abort();
    void reset();

  private:
    std::mutex m_mutex;
    std::condition_variable m_taken;
    std::deque<Slab> m_slabs;
    std::function<void()> m_wake;
    int64_t m_bytes = 0, m_capBytes = 0;
    bool m_aborted = false;
};

} // namespace fovea
