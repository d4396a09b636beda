#pragma once
// Two made-up patients for the study browser and PACS suites: a CT study of
// Jane Doe and an Enhanced MR study of Richard Roe, as DicomWriteOptions
// for writeDicomSeries (never real patients).
#include "DicomWriter.h"

namespace fovea::test {

inline DicomWriteOptions doeCtOptions() {
    DicomWriteOptions ct;
    ct.patientName = "Doe^Jane";
    ct.patientId = "P001";
    ct.patientBirthDate = "19700101";
    ct.studyUid = "1.2.826.0.1.3680043.10.1000.1";
    ct.studyDate = "20240315";
    ct.studyDescription = "CT abdomen";
    ct.description = "CT venous";
    return ct;
}

inline DicomWriteOptions roeMrOptions() {
    DicomWriteOptions mr;
    mr.patientName = "Roe^Richard";
    mr.patientId = "P002";
    mr.studyUid = "1.2.826.0.1.3680043.10.1000.2";
    mr.studyDate = "20231102";
    mr.studyDescription = "MR head";
    mr.description = "MR enhanced";
    mr.modality = DicomModality::MR;
    mr.storage = DicomPixelStorage::Unsigned16;
    mr.multiFrame = true;
    return mr;
}

} // namespace fovea::test
