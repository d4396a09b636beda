#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace fovea {

class StorageScp;

// Fovea's storage SCP for the length of one C-MOVE: listens on `port` as
// `aeTitle` (start() binds the port at once, so a port in use is a clear
// error), writes each image it receives to <SOPInstanceUID>.dcm under
// `outDir` (through a temporary name, renamed once whole), and stops when
// finish() is called and the peer's association is over.
class StorageReceiver {
  public:
    StorageReceiver(std::string aeTitle, uint16_t port, std::string outDir);
    ~StorageReceiver();
    StorageReceiver(const StorageReceiver&) = delete;
    StorageReceiver& operator=(const StorageReceiver&) = delete;

    void start();  // throws PacsError
    void finish(); // waits for the listener thread
    // From now on every image is refused (a cancelled retrieve).
    void refuseFromNowOn();

    int received() const;
    int failed() const;
    std::vector<std::string> files() const;

  private:
    std::unique_ptr<StorageScp> m_scp;
    std::thread m_thread;
};

} // namespace fovea
