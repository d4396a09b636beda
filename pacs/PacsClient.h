#pragma once

// Fovea as a DICOM network client (DCMTK's DcmSCU): C-ECHO, C-FIND at
// patient, study and series level, retrieval of a study or series by
// C-GET, or by C-MOVE to Fovea's own storage SCP (StorageReceiver), and
// C-STORE of files (an export sent to the PACS). Every
// call opens its own association and closes it; errors are PacsError in
// plain words. docs/DESIGN.md, "PACS", has the contract.

#include "PacsNode.h"

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace fovea {

enum class QueryLevel { Patient, Study, Series };
std::optional<QueryLevel>
queryLevelFromName(const std::string& name); // "patient", "study", "series"

// Matching keys; an empty one matches everything. Names may hold DICOM
// wildcards (* and ?); the date is a DICOM range ("20240101-20241231",
// "20240101-", "-20241231" or one date).
struct QueryFilter {
    std::string patientId, patientName, studyUid, modality, studyDate;
};

// One answer: DICOM keyword -> value (multiple values joined by '\').
using DicomRecord = std::map<std::string, std::string>;

// The keywords each level's answers carry.
const std::vector<std::string>& returnKeys(QueryLevel level);

void echo(const PacsNode& node, const PacsSettings& settings);
std::vector<DicomRecord> find(const PacsNode& node, const PacsSettings& settings, QueryLevel level,
                              const QueryFilter& filter);

struct RetrieveRequest {
    std::string studyUid;  // required
    std::string seriesUid; // empty: the whole study
    std::string outDir;    // created if missing; one file per image, <SOPInstanceUID>.dcm
};

struct RetrieveProgress {
    int received = 0, failed = 0;
    int remaining = -1; // as the peer last said; -1: not said
};
// Called after each image and each response of the peer; false cancels.
using RetrieveMonitor = std::function<bool(const RetrieveProgress&)>;

struct RetrieveResult {
    int received = 0, failed = 0;
    bool cancelled = false;
    std::vector<std::string> files; // complete images only, in arrival order
};

// An image is written to a temporary name and renamed once complete, so a
// retrieve that stops half-way (cancelled, peer gone, timeout) leaves only
// whole images under their final names. A lost association after some
// images throws PacsError naming how many arrived; they stay on disk.
RetrieveResult getImages(const PacsNode& node, const PacsSettings& settings,
                         const RetrieveRequest& request, const RetrieveMonitor& monitor = {});
// C-STORE of DICOM files (Part 10, with a meta header) to the peer, on
// one association: each file's SOP class and transfer syntax as it is.
struct StoreProgress {
    int stored = 0, failed = 0, total = 0;
};
// Called after each file; false cancels (the files sent stay sent).
using StoreMonitor = std::function<bool(const StoreProgress&)>;
struct StoreOutcome {
    std::string file;
    bool stored = false;
    std::string message; // "stored", "stored with a warning (status 0xB000)", or why not in plain words
};
struct StoreResult {
    int stored = 0, failed = 0;
    bool cancelled = false;
    std::vector<StoreOutcome> files; // one per file tried, in order
};
// A file that is not DICOM or that the peer refuses is one failed outcome
// and the others go on; a lost association throws PacsError naming how
// many were stored.
StoreResult storeFiles(const PacsNode& node, const PacsSettings& settings, const std::vector<std::string>& files,
                       const StoreMonitor& monitor = {});

// C-MOVE to settings.callingAeTitle, which the peer must know at this
// host and `storagePort`; Fovea's storage SCP listens there meanwhile.
RetrieveResult moveImages(const PacsNode& node, const PacsSettings& settings,
                          const RetrieveRequest& request, uint16_t storagePort,
                          const RetrieveMonitor& monitor = {});

} // namespace fovea
