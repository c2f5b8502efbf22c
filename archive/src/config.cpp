// archive.yaml, read once (config.hpp).

#include "gyrocal/archive/config.hpp"

#include <algorithm>
#include <cctype>
#include <set>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/yaml_reader.hpp"

namespace gyrocal::archive {

namespace {

// A station identity names rows and appears in file names and commands: plain characters only.
bool is_station_id(const std::string& s) {
    return !s.empty() && s.size() <= 64 && std::all_of(s.begin(), s.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '-' || c == '_' || c == '.';
    });
}

}  // namespace

bool names_password(const std::string& database) {
    std::string lower = database;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (lower.find("password") != std::string::npos) {
        return true;  // password=… in a keyword string, ?password=… in a URI
    }
    // postgresql://user:secret@host/db: a colon in the authority before its '@'.
    for (const char* scheme : {"postgresql://", "postgres://"}) {
        if (lower.rfind(scheme, 0) == 0) {
            const std::string rest = lower.substr(std::string_view{scheme}.size());
            const auto at = rest.find('@');
            const auto slash = rest.find('/');
            if (at != std::string::npos && (slash == std::string::npos || at < slash)) {
                return rest.substr(0, at).find(':') != std::string::npos;
            }
        }
    }
    return false;
}

ArchiveConfig load_archive_config(const std::filesystem::path& file) {
    const std::string name = file.string();
    const YAML::Node root = load_yaml_file(name);
    const std::filesystem::path base = std::filesystem::absolute(file).parent_path();
    DiagnosticSink sink;
    ArchiveConfig c;
    c.source = name;
    YamlMapReader r(root, "", name, sink);
    if (!r.valid()) {
        sink.add(yaml_location(name, root.Mark()), "", "the configuration must be a mapping");
        sink.throw_if_any();
    }
    if (const auto db = r.string("database")) {
        c.database = *db;
        if (names_password(c.database)) {
            r.error("database",
                    "the connection names a password; keep it in a libpq service file or "
                    "PGPASSFILE instead (gyrocal-archive(8) \"PASSWORD\")");
        }
    } else if (!r.has("database")) {
        r.error("database", "'database' is required (e.g. \"service=gyrocal\")");
    }
    if (const auto v = r.integer("poll_ms", 50, 2000)) {
        c.poll_ms = *v;
    }
    r.skip("journals");
    const YAML::Node list = root["journals"];
    if (!list || !list.IsSequence() || list.size() == 0) {
        sink.add(yaml_location(name, list ? list.Mark() : root.Mark()), "journals",
                 "'journals' is required: a list of {path, station}");
    } else {
        std::set<std::string> paths;
        for (std::size_t i = 0; i < list.size(); ++i) {
            const std::string prefix = "journals[" + std::to_string(i) + "]";
            YamlMapReader j(list[i], prefix, name, sink);
            if (!j.valid()) {
                sink.add(yaml_location(name, list[i].Mark()), prefix,
                         "expected a mapping {path, station}");
                continue;
            }
            JournalSource s;
            if (const auto p = j.string("path")) {
                const std::filesystem::path path{*p};
                s.path = path.is_absolute() ? path : (base / path).lexically_normal();
                if (!paths.insert(s.path.string()).second) {
                    j.error("path", "'" + s.path.string() + "' is listed twice");
                }
            } else if (!j.has("path")) {
                j.error("path", "'path' is required");
            }
            if (const auto st = j.string("station")) {
                s.station = *st;
                if (!is_station_id(s.station)) {
                    j.error("station",
                            "'" + s.station +
                                "' is no station identity (1 to 64 letters, digits, '-', '_', "
                                "'.')");
                }
            } else if (!j.has("station")) {
                j.error("station", "'station' is required (the station file's station.id)");
            }
            j.reject_unknown();
            c.journals.push_back(std::move(s));
        }
    }
    r.reject_unknown();
    sink.throw_if_any();
    return c;
}

}  // namespace gyrocal::archive
