#include "CommandLine.h"
#include "Commands.h"

namespace fovea {

int runGazeCommand(const QStringList& args) {
    QCommandLineParser parser;
    parser.setApplicationDescription("Check an eye tracker: print smoothed gaze samples as JSON lines.");
    parser.addPositionalArgument("source", "mouse, replay:FILE.csv or opengaze://HOST:PORT");
    parser.addOption({"seconds", "Stop after S seconds.", "S", "10"});
    if (const int code = parseSubcommand(parser, "gaze", args, 1); code >= 0)
        return code;
    printError("gaze", "not yet available (it lands with the inspection tools)");
    return ExitNotAvailable;
}

} // namespace fovea
