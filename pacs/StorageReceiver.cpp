#include "StorageReceiver.h"

#include "PacsNode.h"
#include "StoragePresentation.h"

#include <arpa/inet.h>
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmnet/dstorscp.h>
#include <filesystem>
#include <mutex>
#include <netdb.h>
#include <set>
#include <sys/statvfs.h>

namespace fovea {
namespace {

constexpr Uint32 PollSeconds = 1; // how often the idle listener looks whether to stop

// The addresses `host` resolves to, as text ("127.0.0.1", "::1").
std::set<std::string> addressesOf(const std::string& host) {
    std::set<std::string> out;
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* found = nullptr;
    if (::getaddrinfo(host.c_str(), nullptr, &hints, &found) != 0)
        return out;
    for (const addrinfo* a = found; a; a = a->ai_next) {
        char text[INET6_ADDRSTRLEN] = {};
        const void* raw = a->ai_family == AF_INET
                              ? static_cast<const void*>(
                                    &reinterpret_cast<const sockaddr_in*>(a->ai_addr)->sin_addr)
                              : static_cast<const void*>(
                                    &reinterpret_cast<const sockaddr_in6*>(a->ai_addr)->sin6_addr);
        if (::inet_ntop(a->ai_family, raw, text, sizeof text))
            out.insert(text);
    }
    ::freeaddrinfo(found);
    return out;
}

std::string trimmed(const OFString& text) {
    std::string s = text.c_str();
    while (!s.empty() && s.back() == ' ')
        s.pop_back();
    return s;
}

} // namespace

class StorageScp : public DcmStorageSCP {
  public:
    StorageScp(const std::string& aeTitle, uint16_t port, std::string outDir, ReceiverLimits limits)
        : m_dir(std::move(outDir)), m_aeTitle(aeTitle), m_limits(std::move(limits)) {
        if (!m_limits.peerHost.empty())
            m_peerAddresses = addressesOf(m_limits.peerHost);
        prepareDcmtkNetwork();
        setAETitle(aeTitle.c_str());
        setPort(port);
        setConnectionBlockingMode(DUL_NOBLOCK);
        setConnectionTimeout(PollSeconds);
        setDIMSEBlockingMode(DIMSE_NONBLOCKING);
        setDIMSETimeout(30);
        setOutputDirectory(m_dir.c_str());
        // DcmSCP offers Verification itself: a second context for it would make the profile
        // invalid.
        for (const char* sopClass : storageSopClasses())
            addPresentationContext(sopClass, transferSyntaxes(true));
    }

    std::atomic<bool> stop{false}, refusing{false};

    int received() const {
        const std::lock_guard lock(m_mutex);
        return int(m_files.size());
    }
    int failed() const { return m_failed.load(); }
    std::string refusal() const {
        const std::lock_guard lock(m_mutex);
        return m_refusal;
    }
    std::vector<std::string> files() const {
        const std::lock_guard lock(m_mutex);
        return m_files;
    }

  protected:
    OFBool checkCalledAETitleAccepted(const OFString& calledAE) override {
        if (trimmed(calledAE) == m_aeTitle)
            return OFTrue;
        refuse("an association called '" + trimmed(calledAE) + "', not Fovea's '" + m_aeTitle +
               "'");
        return OFFalse;
    }
    // DCMTK 3.6.7 hands this an empty string; the connected peer's address is getPeerIP's
    // (numeric: prepareDcmtkNetwork turns reverse lookups off).
    OFBool checkCallingHostAccepted(const OFString&) override {
        const std::string from = getPeerIP().c_str();
        if (m_limits.peerHost.empty() || m_peerAddresses.count(from))
            return OFTrue;
        refuse("an association came from " + from + ", not from the PACS asked (" +
               m_limits.peerHost + ")");
        return OFFalse;
    }
    OFBool stopAfterConnectionTimeout() override { return stop.load(); }
    OFBool stopAfterCurrentAssociation() override { return stop.load(); }

    // The peer names the file (its SOP Instance UID): only a UID's characters pass.
    OFCondition generateDirAndFilename(OFString& filename, OFString& directoryName,
                                       OFString& sopClassUID, OFString& sopInstanceUID,
                                       DcmDataset* dataset) override {
        if (sopInstanceUID.empty() && dataset)
            dataset->findAndGetOFString(DCM_SOPInstanceUID, sopInstanceUID);
        if (sopClassUID.empty() && dataset)
            dataset->findAndGetOFString(DCM_SOPClassUID, sopClassUID);
        if (!isFileSafeUid(sopInstanceUID.c_str()))
            return EC_IllegalParameter;
        directoryName = m_dir.c_str();
        filename =
            (std::filesystem::path(m_dir) / (std::string(sopInstanceUID.c_str()) + partSuffix()))
                .c_str();
        return EC_Normal;
    }

    Uint16 checkAndProcessSTORERequest(const T_DIMSE_C_StoreRQ& request,
                                       DcmFileFormat& file) override {
        if (refusing.load()) {
            ++m_failed;
            return STATUS_STORE_Refused_OutOfResources;
        }
        const int64_t bytes = file.getDataset() ? int64_t(file.getDataset()->getLength()) : 0;
        if (const std::string why = roomFor(bytes); !why.empty()) {
            refuse(why);
            ++m_failed;
            return STATUS_STORE_Refused_OutOfResources;
        }
        const Uint16 status = DcmStorageSCP::checkAndProcessSTORERequest(request, file);
        if (status != STATUS_Success)
            ++m_failed;
        else
            m_bytes += bytes;
        return status;
    }

    void notifyInstanceStored(const OFString& filename, const OFString&, const OFString&,
                              DcmDataset*) const override {
        const std::string part = filename.c_str();
        const std::string whole =
            part.substr(0, part.size() - partSuffix().size() + 4); // keeps ".dcm"
        std::error_code ec;
        std::filesystem::rename(part, whole, ec);
        if (ec) {
            std::filesystem::remove(part, ec);
            ++m_failed;
            return;
        }
        const std::lock_guard lock(m_mutex);
        m_files.push_back(whole);
    }

  private:
    // Why an image of `bytes` may not be written now; empty when it may.
    std::string roomFor(int64_t bytes) const {
        if (m_bytes.load() + bytes > m_limits.maxBytes)
            return "the retrieve would write more than " + std::to_string(m_limits.maxBytes >> 20) +
                   " MiB, the limit of one retrieve";
        struct statvfs fs {};
        if (::statvfs(m_dir.c_str(), &fs) == 0 &&
            int64_t(fs.f_bavail) * int64_t(fs.f_frsize) - bytes < m_limits.keepFreeBytes)
            return "the disk of " + m_dir + " is full (" +
                   std::to_string(m_limits.keepFreeBytes >> 20) + " MiB are kept free)";
        return {};
    }
    void refuse(const std::string& why) const {
        const std::lock_guard lock(m_mutex);
        if (m_refusal.empty())
            m_refusal = why;
    }

    std::string m_dir, m_aeTitle;
    ReceiverLimits m_limits;
    std::set<std::string> m_peerAddresses;
    std::atomic<int64_t> m_bytes{0};
    mutable std::string m_refusal;
    mutable std::mutex m_mutex;
    mutable std::vector<std::string> m_files;
    mutable std::atomic<int> m_failed{0};
};

StorageReceiver::StorageReceiver(std::string aeTitle, uint16_t port, std::string outDir,
                                 ReceiverLimits limits)
    : m_scp(std::make_unique<StorageScp>(aeTitle, port, std::move(outDir), std::move(limits))) {}

StorageReceiver::~StorageReceiver() {
    finish();
}

void StorageReceiver::start() {
    const OFCondition c = m_scp->openListenPort();
    if (c.bad())
        throw PacsError("cannot listen for the C-MOVE on port " + std::to_string(m_scp->getPort()) +
                        ": " + std::string(c.text()));
    m_thread = std::thread([scp = m_scp.get()] { scp->acceptAssociations(); });
}

void StorageReceiver::finish() {
    m_scp->stop.store(true);
    if (m_thread.joinable())
        m_thread.join();
}

void StorageReceiver::refuseFromNowOn() {
    m_scp->refusing.store(true);
}
int StorageReceiver::received() const {
    return m_scp->received();
}
int StorageReceiver::failed() const {
    return m_scp->failed();
}
std::string StorageReceiver::refusal() const {
    return m_scp->refusal();
}
std::vector<std::string> StorageReceiver::files() const {
    return m_scp->files();
}

} // namespace fovea
