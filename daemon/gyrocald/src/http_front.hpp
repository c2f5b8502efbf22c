#pragma once
// The HTTP front's backend (daemon/http) over gyrocald's Server: the tokens, the verbs, the
// event stream and the metrics of the same session registry the socket serves.

#include "gyrocal/daemon/server.hpp"
#include "gyrocal/http/backend.hpp"

namespace gyrocal::daemon {

class HttpFront final : public http::Backend {
  public:
    explicit HttpFront(Server& server) : server_(server) {}

    std::optional<http::Principal> authenticate(std::string_view token) override {
        const auto record = server_.tokens().authenticate(token);
        if (!record) {
            return std::nullopt;
        }
        return http::Principal{record->name, record->scope, record->operator_name};
    }
    void request(std::string line, std::function<void(std::string)> done) override {
        server_.request(line, done);
    }
    std::size_t subscribe(const std::optional<std::string>& session,
                          std::function<bool(std::string_view, std::string_view)> sink,
                          std::string& error) override {
        return server_.subscribe(session, std::move(sink), error);
    }
    void unsubscribe(std::size_t id) override { server_.unsubscribe(id); }
    std::string metrics() override { return server_.metrics(); }

  private:
    Server& server_;
};

}  // namespace gyrocal::daemon
