#pragma once

#include <QList>
#include <QObject>
#include <QString>
#include <QStringList>

namespace fovea {

class GazeSource;

// Finds gaze plugins and creates the source a SOURCE string names
// ("mouse", "replay:FILE.csv", "opengaze://HOST:PORT"): the scheme is the
// text before the first ':'. Plugins are found by their metadata, without
// loading them; only the one asked for is loaded.
class GazePluginLoader {
  public:
    struct Plugin {
        QString file;
        QStringList schemes;
        QString description;
    };

    // Searched in this order, the first plugin for a scheme wins:
    // FOVEA_PLUGIN_PATH (':'-separated), the install's plugin folder
    // (relative to the program), the build tree's plugin folder (only for
    // programs inside the build tree), the user's AppDataLocation/plugins.
    static QStringList searchPaths();
    static QString schemeOf(const QString& source);

    // The plugins found, one per scheme, sorted by scheme.
    QList<Plugin> plugins();
    QStringList schemes();
    // A closed source for SOURCE; nullptr with *error set when no plugin
    // serves the scheme, the plugin does not load, or SOURCE is malformed.
    GazeSource* create(const QString& source, QObject* parent, QString* error);

  private:
    void discover();

    bool m_discovered = false;
    QList<Plugin> m_plugins;
};

} // namespace fovea
