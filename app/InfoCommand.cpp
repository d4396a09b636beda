#include "CommandLine.h"
#include "Commands.h"

namespace fovea {

int runInfoCommand(const QStringList& args) {
    QCommandLineParser parser;
    parser.setApplicationDescription("Describe the image series found at PATH as JSON.");
    parser.addPositionalArgument("path", "DICOM file, folder or DICOMDIR; NRRD, MHA or NIfTI file.");
    parser.addOption({"series", "Load this series.", "UID"});
    if (const int code = parseSubcommand(parser, "info", args, 1); code >= 0)
        return code;
    printError("info", "not yet available (it lands with DICOM import)");
    return ExitNotAvailable;
}

} // namespace fovea
