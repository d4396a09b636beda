#pragma once

#include <QStringList>

namespace fovea {

// Exit codes of every subcommand (DESIGN.md); 3 marks a part of the program
// that has not landed yet, so nothing pretends to work.
enum ExitCode { ExitOk = 0, ExitUsage = 1, ExitBadInput = 2, ExitNotAvailable = 3 };

// `fovea render SCENE.json --out FRAME.png [--json] [--frames N] [--overlay]`.
// args start after the subcommand name.
int runRenderCommand(const QStringList& args);
// `fovea info PATH [--series UID]`
int runInfoCommand(const QStringList& args);
// `fovea gaze SOURCE [--seconds S]`
int runGazeCommand(const QStringList& args);
// `fovea pacs echo|find|get|store NODE ...`
int runPacsCommand(const QStringList& args);
// `fovea movie SCENE.json --orbit N --out FILE.mp4|FILE.dcm`
int runMovieCommand(const QStringList& args);

} // namespace fovea
