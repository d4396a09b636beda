#include "CommandLine.h"

#include "Commands.h"

#include <cstdio>

namespace fovea {

void printError(const QString& command, const QString& message) {
    std::fprintf(stderr, "fovea %s: %s\n", qPrintable(command), qPrintable(message));
}

int parseSubcommand(QCommandLineParser& parser, const QString& name, const QStringList& args,
                    int positionalCount) {
    const QCommandLineOption help({"h", "help"}, "Show this help.");
    parser.addOption(help);
    if (!parser.parse(QStringList{QStringLiteral("fovea ") + name} + args)) {
        printError(name, parser.errorText());
        return ExitUsage;
    }
    if (parser.isSet(help)) {
        std::fputs(qPrintable(parser.helpText()), stdout);
        return ExitOk;
    }
    if (parser.positionalArguments().size() != positionalCount) {
        printError(name, QStringLiteral("expected %1 argument(s), got %2 (see --help)")
                             .arg(positionalCount)
                             .arg(parser.positionalArguments().size()));
        return ExitUsage;
    }
    return -1;
}

} // namespace fovea
