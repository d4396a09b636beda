#include "DicomTags.h"

#include "DicomFileChecks.h"
#include "DicomPrefix.h"

#include <algorithm>
#include <cstdio>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <dcmtk/dcmdata/dcstack.h>
#include <dcmtk/dcmdata/dcvr.h>

namespace fovea {
namespace {

// "(1234 bytes)" (by snprintf: GCC 12 warns falsely on the concatenation).
std::string bytesText(unsigned long length) {
    char text[40];
    std::snprintf(text, sizeof text, "(%lu bytes)", length);
    return text;
}

std::string valueOf(DcmElement& element) {
    if (!element.valueLoaded())
        return bytesText(element.getLength());
    if (element.ident() == EVR_SQ || element.ident() == EVR_item)
        return {};
    OFString text;
    if (element.getOFStringArray(text).bad())
        return bytesText(element.getLength());
    std::string v(text.c_str());
    if (v.size() > MaxValueChars)
        v = v.substr(0, MaxValueChars) + "…";
    return v;
}

// The objects of `item` in file order, sequences' items followed by their elements.
void list(DcmItem& item, DicomTagList& out) {
    DcmStack stack;
    while (item.nextObject(stack, OFTrue).good()) {
        if (out.rows.size() >= MaxTagRows) {
            out.truncated = true;
            return;
        }
        DcmObject* object = stack.top();
        if (object->ident() == EVR_item || object->ident() == EVR_dirRecord)
            continue; // an item's own "element" says nothing a viewer shows
        DcmTag tag = object->getTag();
        DicomTagRow row;
        row.tag = tag.toString().c_str();
        row.vr = DcmVR(object->ident()).getVRName();
        row.name = tag.getTagName();
        // The stack holds the element, then an item and its sequence per level, then the dataset.
        row.depth = std::max(0, (int(stack.card()) - 2) / 2);
        if (auto* element = dynamic_cast<DcmElement*>(object))
            row.value = valueOf(*element);
        out.rows.push_back(std::move(row));
    }
}

} // namespace

DicomTagList readDicomTags(const std::string& path) {
    DicomTagList out;
    if (std::string sniff = sniffFile(path); !sniff.empty()) {
        out.error = sniff;
        return out;
    }
    DcmFileFormat file;
    const OFCondition status =
        file.loadFile(path.c_str(), EXS_Unknown, EGL_noChange, HeaderReadLimit);
    if (status.bad()) {
        out.error = status == EC_StreamNotifyClient
                        ? "truncated DICOM file (ends inside an element)"
                        : std::string("damaged DICOM file (") + status.text() + ")";
        return out;
    }
    list(*file.getMetaInfo(), out);
    list(*file.getDataset(), out);
    return out;
}

} // namespace fovea
