#pragma once

#include <QApplication>
#include <QString>

namespace fovea {

// The workstation's QApplication: an exception that escapes an event
// handler or slot is caught here instead of ending the program. It is
// reported once as uncaughtError (the main window shows it in plain words)
// and on stderr; the event is dropped, and the volume and scene stay as
// they were, since every model change is applied only once it succeeded.
class GuardedApplication : public QApplication {
    Q_OBJECT
  public:
    GuardedApplication(int& argc, char** argv);
    bool notify(QObject* receiver, QEvent* event) override;

  signals:
    void uncaughtError(const QString& message);

  private:
    void report(const QString& message);
    bool m_reporting = false;
};

} // namespace fovea
