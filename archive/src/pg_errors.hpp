#pragma once
// Which PostgreSQL failures are the connection gone (private to archive/): the server stopped or
// restarted under the archiver (SQLSTATE class 57P, operator intervention; class 08, connection
// exception), a broken socket, or a commit whose outcome was lost with the connection. Those
// end the pass and reconnect with backoff; any other failure is the one session's.

#include <pqxx/pqxx>
#include <string>

namespace gyrocal::archive {

inline bool connection_lost(const pqxx::failure& e, pqxx::connection& pg) {
    if (dynamic_cast<const pqxx::broken_connection*>(&e) != nullptr ||
        dynamic_cast<const pqxx::in_doubt_error*>(&e) != nullptr || !pg.is_open()) {
        return true;
    }
    if (const auto* sql = dynamic_cast<const pqxx::sql_error*>(&e)) {
        const std::string state = sql->sqlstate();
        return state.rfind("57P", 0) == 0 || state.rfind("08", 0) == 0;
    }
    return false;
}

}  // namespace gyrocal::archive
