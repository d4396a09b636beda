#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace fovea {

class StorageScp;

// What the receiver lets in (DESIGN.md, "PACS"): associations calling
// Fovea's own AE title only, from the node it asked only (when named: its
// host's addresses), and images only while the retrieve has written less
// than maxBytes and the disk keeps keepFreeBytes free.
struct ReceiverLimits {
    std::string peerHost; // empty: any host
    int64_t maxBytes = int64_t(256) << 30;
    int64_t keepFreeBytes = int64_t(256) << 20;
};

// Fovea's storage SCP for the length of one C-MOVE: listens on `port` as
// `aeTitle` (start() binds the port at once, so a port in use is a clear
// error), writes each image it receives to <SOPInstanceUID>.dcm under
// `outDir` (through a temporary name, renamed once whole), and stops when
// finish() is called and the peer's association is over.
class StorageReceiver {
  public:
    StorageReceiver(std::string aeTitle, uint16_t port, std::string outDir, ReceiverLimits limits = {});
    ~StorageReceiver();
    StorageReceiver(const StorageReceiver&) = delete;
    StorageReceiver& operator=(const StorageReceiver&) = delete;

    void start();  // throws PacsError
    void finish(); // waits for the listener thread
    // From now on every image is refused (a cancelled retrieve).
    void refuseFromNowOn();

    int received() const;
    int failed() const;
    // Why images or associations were refused, in plain words (the first
    // reason); empty when none was.
    std::string refusal() const;
    std::vector<std::string> files() const;

  private:
    std::unique_ptr<StorageScp> m_scp;
    std::thread m_thread;
};

} // namespace fovea
