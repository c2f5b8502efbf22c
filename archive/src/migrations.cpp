// `gyrocal-archive migrate` (migrations.hpp).

#include "gyrocal/archive/migrations.hpp"

#include <set>
#include <string>

namespace gyrocal::archive {

int latest_migration() {
    int latest = 0;
    for (const auto& m : migrations()) {
        latest = std::max(latest, m.version);
    }
    return latest;
}

std::vector<int> migrate(pqxx::connection& db) {
    pqxx::work w(db);
    w.exec0(
        "CREATE TABLE IF NOT EXISTS schema_migrations (version integer PRIMARY KEY, name text "
        "NOT NULL, applied_at timestamptz NOT NULL DEFAULT now())");
    // Two migrates at once: the second waits here, then sees the first's rows.
    w.exec0("LOCK TABLE schema_migrations IN EXCLUSIVE MODE");
    std::set<int> done;
    for (const auto& row : w.exec("SELECT version FROM schema_migrations")) {
        done.insert(row[0].as<int>());
    }
    std::vector<int> applied;
    for (const auto& m : migrations()) {
        if (done.count(m.version) != 0) {
            continue;
        }
        w.exec0(std::string{m.sql});
        w.exec_params0("INSERT INTO schema_migrations (version, name) VALUES ($1, $2)", m.version,
                       std::string{m.name});
        applied.push_back(m.version);
    }
    w.commit();
    return applied;
}

int applied_version(pqxx::connection& db) {
    pqxx::read_transaction r(db);
    if (r.exec1("SELECT to_regclass('schema_migrations') IS NULL")[0].as<bool>()) {
        return 0;
    }
    return r.exec1("SELECT COALESCE(max(version), 0) FROM schema_migrations")[0].as<int>();
}

}  // namespace gyrocal::archive
