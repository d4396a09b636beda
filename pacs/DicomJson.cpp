#include "DicomJson.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QJsonValue>
#include <QStringList>
#include <cstdio>
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctag.h>

namespace fovea {
namespace {

// "0020000D" for StudyInstanceUID; empty for a keyword DCMTK does not know.
QString tagKey(const std::string& keyword) {
    DcmTag tag;
    if (DcmTag::findTagFromName(keyword.c_str(), tag).bad())
        return {};
    char key[9];
    std::snprintf(key, sizeof key, "%04X%04X", tag.getGroup(), tag.getElement());
    return QString::fromLatin1(key);
}

QString valueText(const QJsonValue& v) {
    if (v.isString())
        return v.toString();
    if (v.isDouble()) {
        const double d = v.toDouble();
        return d == double(qint64(d)) ? QString::number(qint64(d)) : QString::number(d, 'g', 17);
    }
    if (v.isObject()) // a person name: its groups
        return v.toObject().value("Alphabetic").toString();
    return {};
}

QString elementText(const QJsonValue& element) {
    QStringList values;
    for (const QJsonValue& v : element.toObject().value("Value").toArray())
        values << valueText(v);
    return values.join('\\');
}

QJsonDocument parse(const QByteArray& json, const std::string& from) {
    if (json.trimmed().isEmpty())
        return QJsonDocument(QJsonArray());
    QJsonParseError error{};
    const QJsonDocument doc = QJsonDocument::fromJson(json, &error);
    if (doc.isNull())
        throw PacsError(from + " answered with JSON that does not parse (" +
                        error.errorString().toStdString() + " at byte " +
                        std::to_string(error.offset) + ")");
    return doc;
}

} // namespace

std::vector<DicomRecord> recordsFromDicomJson(const QByteArray& json,
                                              const std::vector<std::string>& keywords,
                                              const std::string& from, int maxAnswers) {
    const QJsonDocument doc = parse(json, from);
    if (!doc.isArray())
        throw PacsError(from + " answered the search with JSON that is no list of matches");
    const QJsonArray matches = doc.array();
    if (matches.size() > maxAnswers)
        throw PacsError(from + " answered with more than " + std::to_string(maxAnswers) +
                        " matches: narrow the query");
    std::vector<QString> keys;
    for (const std::string& k : keywords)
        keys.push_back(tagKey(k));
    std::vector<DicomRecord> records;
    for (const QJsonValue& match : matches) {
        if (!match.isObject())
            throw PacsError(from + " answered the search with a match that is no JSON object");
        const QJsonObject object = match.toObject();
        DicomRecord record;
        for (size_t i = 0; i < keywords.size(); ++i)
            record[keywords[i]] = keys[i].isEmpty()
                                      ? std::string()
                                      : elementText(object.value(keys[i])).toStdString();
        records.push_back(std::move(record));
    }
    return records;
}

std::string stowOutcome(const QByteArray& json, const std::string& sopInstance) {
    const QJsonDocument doc = parse(json, "the PACS");
    const QJsonObject answer = doc.object();
    const auto instanceOf = [](const QJsonValue& item) {
        return elementText(item.toObject().value("00081155"))
            .toStdString(); // ReferencedSOPInstanceUID
    };
    const QJsonArray stored = answer.value("00081199").toObject().value("Value").toArray();
    for (const QJsonValue& item : stored)
        if (sopInstance.empty() || instanceOf(item) == sopInstance)
            return {};
    const QJsonArray failed = answer.value("00081198").toObject().value("Value").toArray();
    for (const QJsonValue& item : failed)
        if (sopInstance.empty() || instanceOf(item) == sopInstance) {
            const QString reason = elementText(item.toObject().value("00081197")); // FailureReason
            bool ok = false;
            const int code = reason.toInt(&ok);
            return ok ? "refused by the PACS (failure reason 0x" +
                            QString::number(code, 16)
                                .toUpper()
                                .rightJustified(4, '0')
                                .toStdString() +
                            ")"
                      : std::string("refused by the PACS");
        }
    return "the PACS's answer does not name this image as stored";
}

} // namespace fovea
