#include "CommandLine.h"

#include "Commands.h"

#include <cstdio>

namespace fovea {

void printError(const QString& command, const QString& message) {
    std::fprintf(stderr, "fovea %s: %s\n", qPrintable(command), qPrintable(message));
}

int parseSubcommand(QCommandLineParser& parser, const QString& name, const QStringList& args,
                    int positionalCount, bool orMore) {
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
    const qsizetype given = parser.positionalArguments().size();
    if (orMore ? given < positionalCount : given != positionalCount) {
        printError(name, QStringLiteral("expected %1%2 argument(s), got %3 (see --help)")
                             .arg(positionalCount)
                             .arg(orMore ? QStringLiteral(" or more") : QString())
                             .arg(parser.positionalArguments().size()));
        return ExitUsage;
    }
    return -1;
}

} // namespace fovea
