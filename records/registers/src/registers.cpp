#include "gyrocal/records/registers.hpp"

#include <cstdlib>
#include <exception>
#include <pqxx/pqxx>
#include <utility>

#include "queries.hpp"

namespace gyrocal::records {

struct Registers::Impl {
    explicit Impl(const std::string& conninfo) : connection(conninfo) {
        // Each filter is "($n = '' OR column = $n)": a plan made for the values given folds
        // the unused ones away and uses the column's index, where a generic plan, which
        // PostgreSQL switches a prepared statement to after five runs, must scan
        // (docs/records.md "Scale": certificates --serial went from 24 ms to 2 ms at p50).
        pqxx::nontransaction{connection}.exec0("SET plan_cache_mode = force_custom_plan");
        for (const Query& q : kQueries) {
            connection.prepare(q.name, q.sql);
        }
    }
    pqxx::connection connection;
    bool refused_prepared = false;
};

namespace {

std::string text_of(const pqxx::field& f) {
    return f.is_null() ? std::string{} : f.c_str();
}

std::optional<double> number_of(const pqxx::field& f) {
    if (f.is_null()) {
        return std::nullopt;
    }
    return f.as<double>();
}

// Runs `body` in one read-only transaction; a database error becomes `error`.
template <typename Body>
auto read_only(pqxx::connection& c, RecordsError& error, Body body)
    -> std::optional<decltype(body(std::declval<pqxx::read_transaction&>()))> {
    try {
        pqxx::read_transaction tx{c};
        auto value = body(tx);
        tx.commit();
        return value;
    } catch (const std::exception& e) {
        error.message = e.what();
        return std::nullopt;
    }
}

}  // namespace

Registers::Registers(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Registers::~Registers() = default;

std::unique_ptr<Registers> Registers::open(const std::string& conninfo, RecordsError& error) {
    try {
        return std::unique_ptr<Registers>(new Registers(std::make_unique<Impl>(conninfo)));
    } catch (const std::exception& e) {
        error.message = "cannot reach the archive: " + std::string{e.what()};
        return nullptr;
    }
}

std::optional<std::vector<CertificateRow>> Registers::certificates(const CertificateFilter& f,
                                                                   RecordsError& error) {
    return read_only(impl_->connection, error, [&](pqxx::read_transaction& tx) {
        const pqxx::result r = tx.exec_prepared(kCertificates.name, f.number, f.serial, f.customer,
                                                f.since, f.until, f.station);
        std::vector<CertificateRow> rows;
        rows.reserve(r.size());
        for (const auto& row : r) {
            CertificateRow c;
            c.station = text_of(row["station"]);
            c.session = text_of(row["session"]);
            c.number = text_of(row["number"]);
            c.version = row["version"].as<int>();
            c.replaces = text_of(row["replaces"]);
            c.replaced_by = text_of(row["replaced_by"]);
            c.state = c.replaced_by.empty() ? "current" : "replaced";
            c.correction = text_of(row["correction"]);
            c.issued_at = text_of(row["issued_at"]);
            c.signatory = text_of(row["signatory"]);
            c.instrument_model = text_of(row["instrument_model"]);
            c.instrument_serial = text_of(row["instrument_serial"]);
            c.customer = text_of(row["customer"]);
            rows.push_back(std::move(c));
        }
        return rows;
    });
}

std::optional<std::string> Registers::document(const std::string& station,
                                               const std::string& number, int version, bool xml,
                                               RecordsError& error) {
    auto found = read_only(
        impl_->connection, error, [&](pqxx::read_transaction& tx) -> std::optional<std::string> {
            const pqxx::result r = tx.exec_prepared(kDocument.name, number, version, xml, station);
            if (r.empty() || r[0][0].is_null()) {
                return std::nullopt;
            }
            const pqxx::binarystring bytes{r[0][0]};
            return bytes.str();
        });
    if (!found) {
        return std::nullopt;
    }
    if (!*found) {
        error.message =
            version == 0 ? "no certificate " + number
                         : "certificate " + number + " has no version " + std::to_string(version);
        return std::nullopt;
    }
    return *std::move(*found);
}

std::optional<std::vector<Calibration>> Registers::instrument(const std::string& serial,
                                                              RecordsError& error) {
    return read_only(impl_->connection, error, [&](pqxx::read_transaction& tx) {
        const pqxx::result r = tx.exec_prepared(kInstrument.name, serial);
        std::vector<Calibration> rows;
        rows.reserve(r.size());
        for (const auto& row : r) {
            Calibration c;
            c.station = text_of(row["station"]);
            c.session = text_of(row["session"]);
            c.date = text_of(row["date"]);
            c.number = text_of(row["number"]);
            c.k = {number_of(row["k"]), number_of(row["k_u"])};
            c.e = {number_of(row["e"]), number_of(row["e_u"])};
            c.r = {number_of(row["r"]), number_of(row["r_u"])};
            rows.push_back(std::move(c));
        }
        return rows;
    });
}

std::optional<std::vector<Standard>> Registers::standards(const std::string& due_before,
                                                          RecordsError& error) {
    return read_only(impl_->connection, error, [&](pqxx::read_transaction& tx) {
        const pqxx::result r = tx.exec_prepared(kStandards.name, due_before);
        std::vector<Standard> rows;
        rows.reserve(r.size());
        for (const auto& row : r) {
            Standard s;
            s.station = text_of(row["station"]);
            s.role = text_of(row["role"]);
            s.serial = text_of(row["serial"]);
            s.manufacturer = text_of(row["manufacturer"]);
            s.model = text_of(row["model"]);
            s.certificate = text_of(row["certificate"]);
            s.calibrated_by = text_of(row["calibrated_by"]);
            s.due = text_of(row["due"]);
            rows.push_back(std::move(s));
        }
        return rows;
    });
}

std::optional<std::vector<Use>> Registers::used_by(const std::string& serial,
                                                   const std::string& since, RecordsError& error) {
    return read_only(impl_->connection, error, [&](pqxx::read_transaction& tx) {
        const pqxx::result r = tx.exec_prepared(kUsedBy.name, serial, since);
        std::vector<Use> rows;
        rows.reserve(r.size());
        for (const auto& row : r) {
            Use u;
            u.station = text_of(row["station"]);
            u.session = text_of(row["session"]);
            u.role = text_of(row["role"]);
            u.number = text_of(row["number"]);
            u.issued_at = text_of(row["issued_at"]);
            u.instrument_serial = text_of(row["instrument_serial"]);
            u.customer = text_of(row["customer"]);
            rows.push_back(std::move(u));
        }
        return rows;
    });
}

std::optional<std::vector<Refusal>> Registers::refused(RecordsError& error) {
    // The table comes with migration 3: an archive not yet migrated says so rather than
    // "relation does not exist" (libpqxx prepares on first use, so this is asked first).
    const auto has_table = read_only(impl_->connection, error, [](pqxx::read_transaction& tx) {
        return tx.exec1("SELECT to_regclass('refused_sessions') IS NOT NULL")[0].as<bool>();
    });
    if (!has_table) {
        return std::nullopt;
    }
    if (!*has_table) {
        error.message =
            "the archive has no refused_sessions table: its schema predates migration 3 (run "
            "gyrocal-archive migrate)";
        return std::nullopt;
    }
    if (!impl_->refused_prepared) {
        impl_->connection.prepare(kRefused.name, kRefused.sql);
        impl_->refused_prepared = true;
    }
    return read_only(impl_->connection, error, [&](pqxx::read_transaction& tx) {
        const pqxx::result r = tx.exec_prepared(kRefused.name);
        std::vector<Refusal> rows;
        rows.reserve(r.size());
        for (const auto& row : r) {
            Refusal f;
            f.station = text_of(row["station"]);
            f.journal = text_of(row["journal"]);
            f.session = text_of(row["session"]);
            f.journal_path = text_of(row["journal_path"]);
            f.stated_station = text_of(row["stated_station"]);
            f.reason = text_of(row["reason"]);
            f.first_at = text_of(row["first_at"]);
            f.last_at = text_of(row["last_at"]);
            rows.push_back(std::move(f));
        }
        return rows;
    });
}

DatabaseSource database_source(const std::string& database, bool config_named) {
    if (!database.empty()) {
        return DatabaseSource::given;
    }
    const char* service = std::getenv("PGSERVICE");
    if (!config_named && service != nullptr && *service != '\0') {
        return DatabaseSource::pgservice;
    }
    return DatabaseSource::archive_config;
}

}  // namespace gyrocal::records
