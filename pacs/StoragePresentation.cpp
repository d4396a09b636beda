#include "StoragePresentation.h"

#include <cstdlib>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmnet/dul.h>
#include <dcmtk/oflog/oflog.h>
#include <mutex>
#include <string>
#include <unistd.h>

namespace fovea {

const std::vector<const char*>& storageSopClasses() {
    static const std::vector<const char*> classes{
        UID_CTImageStorage,
        UID_EnhancedCTImageStorage,
        UID_LegacyConvertedEnhancedCTImageStorage,
        UID_MRImageStorage,
        UID_EnhancedMRImageStorage,
        UID_LegacyConvertedEnhancedMRImageStorage,
        UID_PositronEmissionTomographyImageStorage,
        UID_SecondaryCaptureImageStorage,
        UID_MultiframeGrayscaleWordSecondaryCaptureImageStorage,
    };
    return classes;
}

OFList<OFString> transferSyntaxes(bool storage) {
    OFList<OFString> syntaxes;
    syntaxes.push_back(UID_LittleEndianExplicitTransferSyntax);
    syntaxes.push_back(UID_LittleEndianImplicitTransferSyntax);
    if (storage) {
        syntaxes.push_back(UID_JPEGProcess14SV1TransferSyntax);
        syntaxes.push_back(UID_JPEGLSLosslessTransferSyntax);
        syntaxes.push_back(UID_RLELosslessTransferSyntax);
        syntaxes.push_back(UID_JPEG2000LosslessOnlyTransferSyntax);
    }
    return syntaxes;
}

bool isFileSafeUid(const std::string& uid) {
    return !uid.empty() && uid.size() <= 64 &&
           uid.find_first_not_of("0123456789.") == std::string::npos;
}

void prepareDcmtkNetwork() {
    static std::once_flag once;
    std::call_once(once, [] {
        OFLog::configure(OFLogger::OFF_LOG_LEVEL);
        setenv("TCP_NODELAY", "1", 0); // read by DCMTK's dul.cc at each connection
        // A caller's numeric address, not its reverse DNS name: what the receiver checks
        // against the PACS asked, and no DNS timeout while a peer waits.
        dcmDisableGethostbyaddr.set(OFTrue);
    });
}

std::string partSuffix() {
    return ".dcm." + std::to_string(::getpid()) + ".part";
}

} // namespace fovea
