#pragma once

#include <QCommandLineParser>
#include <QString>
#include <QStringList>

namespace fovea {

// Parses a subcommand's arguments; prints the error or the help itself.
// Returns -1 when the caller should go on, else the exit code to return.
int parseSubcommand(QCommandLineParser& parser, const QString& name, const QStringList& args,
                    int positionalCount, bool orMore = false); // orMore: at least positionalCount

void printError(const QString& command, const QString& message);

} // namespace fovea
