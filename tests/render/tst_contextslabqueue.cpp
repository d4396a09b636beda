#include "ContextSlabQueue.h"

#include <QTest>

#include <atomic>
#include <thread>
#include <vector>

using namespace fovea;

// The hand-off between the thread that builds the context volume and the GL
// thread that uploads it.
class TestContextSlabQueue : public QObject {
    Q_OBJECT
  private slots:
    // Without a waker nothing waits: a caller that builds, then uploads on
    // one thread, finds every slab.
    void unboundedWithoutAWaker() {
        ContextSlabQueue q;
        const std::vector<int16_t> voxels(1000, 7);
        for (int z = 0; z < 50; ++z)
            QVERIFY(q.push(z, 1, voxels.data(), int64_t(voxels.size())));
        const auto slabs = q.takeAll();
        QCOMPARE(int(slabs.size()), 50);
        QCOMPARE(slabs[49].z0, int64_t(49));
        QCOMPARE(slabs[0].voxels, voxels);
    }

    // With one, the producer runs at most a cap ahead of the consumer, and
    // every slab arrives once, in order.
    void boundedByTheCap() {
        ContextSlabQueue q;
        std::atomic<int> wakes{0};
        constexpr int64_t Slab = 512; // voxels, 1 KiB
        q.setWaker([&] { ++wakes; }, 2 * Slab * 2);
        std::atomic<int> pushed{0};
        std::thread producer([&] {
            const std::vector<int16_t> voxels(Slab, 1);
            for (int z = 0; z < 40; ++z) {
                q.push(z, 1, voxels.data(), Slab);
                ++pushed;
            }
        });
        std::vector<int64_t> seen;
        while (seen.size() < 40) {
            QVERIFY(pushed.load() - int(seen.size()) <= 4); // cap plus the slab that crossed it
            for (const auto& s : q.takeAll())
                seen.push_back(s.z0);
            std::this_thread::yield();
        }
        producer.join();
        for (int z = 0; z < 40; ++z)
            QCOMPARE(seen[size_t(z)], int64_t(z));
        QCOMPARE(wakes.load(), 40);
    }

    // A consumer that stops taking (it is about to wait for the build)
    // aborts: a producer blocked on a full queue goes on, its slabs dropped,
    // until reset.
    void abortReleasesAWaitingProducer() {
        ContextSlabQueue q;
        q.setWaker([] {}, 0);
        const std::vector<int16_t> voxels(64, 3);
        std::atomic<int> refused{0};
        std::thread producer([&] {
            for (int z = 0; z < 10; ++z)
                if (!q.push(z, 1, voxels.data(), 64))
                    ++refused;
        });
        QTest::qWait(50); // it has pushed one and waits on the full queue
        q.abort();
        producer.join();
        QCOMPARE(refused.load(), 9);
        QVERIFY(q.takeAll().empty());
        q.reset();
        QVERIFY(q.push(0, 1, voxels.data(), 64));
        QCOMPARE(int(q.takeAll().size()), 1);
    }
};

QTEST_GUILESS_MAIN(TestContextSlabQueue)
#include "tst_contextslabqueue.moc"
