#include "StorageReceiver.h"

#include "PacsNode.h"
#include "StoragePresentation.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmnet/dstorscp.h>
#include <filesystem>
#include <mutex>

namespace fovea {
namespace {

constexpr Uint32 PollSeconds = 1; // how often the idle listener looks whether to stop

} // namespace

class StorageScp : public DcmStorageSCP {
  public:
    StorageScp(const std::string& aeTitle, uint16_t port, std::string outDir)
        : m_dir(std::move(outDir)) {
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
    std::vector<std::string> files() const {
        const std::lock_guard lock(m_mutex);
        return m_files;
    }

  protected:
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
        const Uint16 status = DcmStorageSCP::checkAndProcessSTORERequest(request, file);
        if (status != STATUS_Success)
            ++m_failed;
        return status;
    }

    void notifyInstanceStored(const OFString& filename, const OFString&, const OFString&,
                              DcmDataset*) const override {
        const std::string part = filename.c_str();
        const std::string whole = part.substr(0, part.size() - partSuffix().size() + 4); // keeps ".dcm"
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
    std::string m_dir;
    mutable std::mutex m_mutex;
    mutable std::vector<std::string> m_files;
    mutable std::atomic<int> m_failed{0};
};

StorageReceiver::StorageReceiver(std::string aeTitle, uint16_t port, std::string outDir)
    : m_scp(std::make_unique<StorageScp>(aeTitle, port, std::move(outDir))) {}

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
std::vector<std::string> StorageReceiver::files() const {
    return m_scp->files();
}

} // namespace fovea
