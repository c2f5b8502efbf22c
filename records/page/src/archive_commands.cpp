// gyrocal-archive serve and token (archive_commands.hpp).
#include "gyrocal/records/archive_commands.hpp"

#include <iostream>

#include "gyrocal/records/page_server.hpp"

namespace gyrocal::records {

std::optional<int> run_archive_commands(const ArchiveCommands& c,
                                        const std::function<std::string()>& config_database,
                                        const std::atomic<bool>& stop) {
    if (c.token_create != nullptr && c.token_create->parsed()) {
        return records_token("create", c.name, c.tokens, std::cout, std::cerr);
    }
    if (c.token_revoke != nullptr && c.token_revoke->parsed()) {
        return records_token("revoke", c.name, c.tokens, std::cout, std::cerr);
    }
    if (c.serve != nullptr && c.serve->parsed()) {
        const std::string database = c.database.empty() ? config_database() : c.database;
        return serve_records(c.listen, c.tokens, database, stop, std::cout, std::cerr);
    }
    return std::nullopt;
}

}  // namespace gyrocal::records
