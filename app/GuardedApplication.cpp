#include "GuardedApplication.h"

#include <cstdio>
#include <exception>
#include <new>

namespace fovea {

GuardedApplication::GuardedApplication(int& argc, char** argv) : QApplication(argc, argv) {}

bool GuardedApplication::notify(QObject* receiver, QEvent* event) {
    try {
        return QApplication::notify(receiver, event);
    } catch (const std::bad_alloc&) {
        report(tr("Not enough memory for the last action; it was abandoned."));
    } catch (const std::exception& e) {
        report(tr("The last action failed and was abandoned: %1").arg(QString::fromUtf8(e.what())));
    } catch (...) {
        report(tr("The last action failed and was abandoned."));
    }
    return false;
}

void GuardedApplication::report(const QString& message) {
    std::fprintf(stderr, "fovea: %s\n", qPrintable(message));
    if (m_reporting) // a receiver of the signal threw as well: stderr only
        return;
    m_reporting = true;
    try {
        emit uncaughtError(message);
    } catch (...) {
        std::fprintf(stderr, "fovea: the error report itself failed\n");
    }
    m_reporting = false;
}

} // namespace fovea
