#include "GazePluginLoader.h"

#include "GazeSource.h"

#include <QCoreApplication>
#include <QDir>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonObject>
#include <QLibrary>
#include <QPluginLoader>
#include <QStandardPaths>

#include <algorithm>

namespace fovea {
namespace {

QString applicationDir() {
    return QCoreApplication::instance() ? QCoreApplication::applicationDirPath() : QString();
}

// The build tree's plugins would shadow an installed program's own ones,
// so they are searched only by programs that run from the build tree.
bool runsFromBuildTree() {
    const QString app = QDir::cleanPath(applicationDir());
    const QString build = QDir::cleanPath(QStringLiteral(FOVEA_BUILD_DIR));
    return !app.isEmpty() && (app == build || app.startsWith(build + QLatin1Char('/')));
}

QStringList stringList(const QJsonValue& value) {
    QStringList list;
    for (const QJsonValue& v : value.toArray())
        if (v.isString())
            list << v.toString();
    return list;
}

// The plugin's metadata, when FILE is a gaze plugin of this interface version.
bool readPlugin(const QString& file, GazePluginLoader::Plugin* plugin) {
    const QJsonObject meta = QPluginLoader(file).metaData();
    if (meta.value(QLatin1String("IID")).toString() != QLatin1String(FOVEA_GAZE_SOURCE_IID))
        return false;
    const QJsonObject own = meta.value(QLatin1String("MetaData")).toObject();
    plugin->file = file;
    plugin->schemes = stringList(own.value(QLatin1String("schemes")));
    plugin->description = own.value(QLatin1String("description")).toString();
    return !plugin->schemes.isEmpty();
}

} // namespace

QStringList GazePluginLoader::searchPaths() {
    QStringList paths;
    const QString env = qEnvironmentVariable("FOVEA_PLUGIN_PATH");
    for (const QString& p : env.split(QDir::listSeparator(), Qt::SkipEmptyParts))
        paths << QDir::cleanPath(p);
    if (const QString app = applicationDir(); !app.isEmpty())
        paths << QDir::cleanPath(app + QLatin1Char('/') + QStringLiteral(FOVEA_PLUGIN_RELDIR));
    if (runsFromBuildTree())
        paths << QDir::cleanPath(QStringLiteral(FOVEA_BUILD_PLUGIN_DIR));
    if (const QString data = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation);
        !data.isEmpty())
        paths << data + QStringLiteral("/plugins");
    paths.removeDuplicates();
    return paths;
}

QString GazePluginLoader::schemeOf(const QString& source) {
    return source.section(QLatin1Char(':'), 0, 0).trimmed().toLower();
}

void GazePluginLoader::discover() {
    if (m_discovered)
        return;
    m_discovered = true;
    QStringList taken;
    for (const QString& dir : searchPaths()) {
        const QFileInfoList files = QDir(dir).entryInfoList(QDir::Files, QDir::Name);
        for (const QFileInfo& info : files) {
            Plugin plugin;
            if (!QLibrary::isLibrary(info.fileName()) || !readPlugin(info.absoluteFilePath(), &plugin))
                continue;
            plugin.schemes.removeIf([&](const QString& s) { return taken.contains(s); });
            if (plugin.schemes.isEmpty())
                continue;
            taken << plugin.schemes;
            m_plugins << plugin;
        }
    }
    std::sort(m_plugins.begin(), m_plugins.end(),
              [](const Plugin& a, const Plugin& b) { return a.schemes.first() < b.schemes.first(); });
}

QList<GazePluginLoader::Plugin> GazePluginLoader::plugins() {
    discover();
    return m_plugins;
}

QStringList GazePluginLoader::schemes() {
    QStringList all;
    for (const Plugin& p : plugins())
        all << p.schemes;
    all.sort();
    return all;
}

GazeSource* GazePluginLoader::create(const QString& source, QObject* parent, QString* error) {
    const QString scheme = schemeOf(source);
    const QList<Plugin> found = plugins();
    const auto it = std::find_if(found.begin(), found.end(),
                                 [&](const Plugin& p) { return p.schemes.contains(scheme); });
    if (it == found.end()) {
        *error = found.isEmpty()
                     ? QStringLiteral("no gaze plugins found (searched %1)").arg(searchPaths().join(", "))
                     : QStringLiteral("unknown gaze source '%1' (available: %2)")
                           .arg(source, schemes().join(", "));
        return nullptr;
    }
    QPluginLoader loader(it->file);
    auto* factory = qobject_cast<GazeSourceFactory*>(loader.instance());
    if (!factory) {
        *error = QStringLiteral("cannot load the %1 plugin %2: %3")
                     .arg(scheme, it->file, loader.isLoaded() ? QStringLiteral("not a gaze plugin")
                                                              : loader.errorString());
        return nullptr;
    }
    return factory->create(source, parent, error);
}

} // namespace fovea
