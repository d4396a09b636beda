#pragma once

#include "PacsClient.h"

#include <QByteArray>
#include <string>
#include <vector>

namespace fovea {

// The DICOM JSON model (PS3.18 F.2) as DICOMweb's QIDO-RS and STOW-RS
// answer it, read as the hostile input it is: a body that does not parse,
// or is not an array of objects, is PacsError naming `from`; an element of
// an unexpected shape is read as empty, never as a crash.

// QIDO-RS matches: each object's `keywords` as DIMSE records hold them
// (multiple values joined by '\', a person name's alphabetic group,
// numbers as their decimal text). At most `maxAnswers` objects.
std::vector<DicomRecord> recordsFromDicomJson(const QByteArray& json,
                                              const std::vector<std::string>& keywords,
                                              const std::string& from, int maxAnswers);

// A STOW-RS answer for one instance: "" when it is among the referenced
// (stored) instances, else why not ("refused by the PACS (failure reason
// 0xA700)"); `sopInstance` empty accepts any single referenced instance.
std::string stowOutcome(const QByteArray& json, const std::string& sopInstance);

} // namespace fovea
