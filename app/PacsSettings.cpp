#include "PacsSettings.h"

#include <QSettings>

namespace fovea {

PacsSettings PacsPreferences::clientSettings() const {
    PacsSettings s;
    s.callingAeTitle = ownAeTitle.toStdString();
    return s;
}

WebAccess webAccess(const QString& user, const QString& secretFile, const QString& caFile) {
    WebAccess a;
    a.user = user.trimmed().toStdString();
    (a.user.empty() ? a.tokenFile : a.passwordFile) = secretFile.trimmed().toStdString();
    a.caFile = caFile.trimmed().toStdString();
    return a;
}

PacsPreferences loadPacsPreferences() {
    QSettings settings;
    PacsPreferences p;
    const int count = settings.beginReadArray("pacs/nodes");
    for (int i = 0; i < count; ++i) {
        settings.setArrayIndex(i);
        const QString name = settings.value("name").toString();
        auto node = parsePacsNode(settings.value("node").toString().toStdString());
        if (node && node->web)
            node->access = webAccess(settings.value("user").toString(), settings.value("secretFile").toString(),
                                     settings.value("caFile").toString());
        if (node && !name.trimmed().isEmpty())
            p.nodes.append({name.trimmed(), *node});
    }
    settings.endArray();
    const QString own = settings.value("pacs/ownAeTitle", p.ownAeTitle).toString();
    if (validAeTitle(own.toStdString()))
        p.ownAeTitle = own;
    const int port = settings.value("pacs/storagePort", p.storagePort).toInt();
    if (port >= 1 && port <= 65535)
        p.storagePort = port;
    p.retrieveByMove = settings.value("pacs/retrieveByMove", false).toBool();
    return p;
}

QString savePacsPreferences(const PacsPreferences& p) {
    QSettings settings;
    settings.beginWriteArray("pacs/nodes", int(p.nodes.size()));
    for (int i = 0; i < p.nodes.size(); ++i) {
        settings.setArrayIndex(i);
        settings.setValue("name", p.nodes[i].name);
        const PacsNode& node = p.nodes[i].node;
        settings.setValue("node", QString::fromStdString(nodeName(node)));
        const WebAccess& a = node.access; // the files' names: the secrets stay in them
        settings.setValue("user", QString::fromStdString(a.user));
        settings.setValue("secretFile", QString::fromStdString(a.user.empty() ? a.tokenFile : a.passwordFile));
        settings.setValue("caFile", QString::fromStdString(a.caFile));
    }
    settings.endArray();
    settings.setValue("pacs/ownAeTitle", p.ownAeTitle);
    settings.setValue("pacs/storagePort", p.storagePort);
    settings.setValue("pacs/retrieveByMove", p.retrieveByMove);
    settings.sync();
    if (settings.status() == QSettings::NoError)
        return {};
    return QStringLiteral("the PACS settings were not saved: %1 cannot be written (is the disk full?)")
        .arg(settings.fileName());
}

} // namespace fovea
