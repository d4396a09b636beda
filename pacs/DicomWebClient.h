#pragma once

// PacsClient's calls for a DICOMweb node (node.web): QIDO-RS for C-FIND,
// WADO-RS for C-GET, STOW-RS for C-STORE, a QIDO-RS search for C-ECHO.
// Same contracts and errors as the DIMSE ones (DESIGN.md, "DICOMweb");
// PacsClient dispatches here, so callers see one API.

#include "FileKind.h"
#include "PacsClient.h"

namespace fovea {

void webEcho(const PacsNode& node, const PacsSettings& settings);
std::vector<DicomRecord> webFind(const PacsNode& node, const PacsSettings& settings,
                                 QueryLevel level, const QueryFilter& filter);
RetrieveResult webGet(const PacsNode& node, const PacsSettings& settings,
                      const RetrieveRequest& request, const RetrieveMonitor& monitor);
StoreResult webStore(const PacsNode& node, const PacsSettings& settings,
                     const std::vector<std::string>& files, const std::vector<FileKind>& kinds,
                     const StoreMonitor& monitor);

} // namespace fovea
