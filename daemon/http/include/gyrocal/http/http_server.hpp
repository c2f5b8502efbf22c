#pragma once
// The console's HTTP/1.1 server (Boost.Beast), plain or TLS, on the daemon's io_context: the
// routes of routes.hpp over a Backend. Beast stays in the .cpp: this header is what gyrocald
// includes.

#include <boost/asio/io_context.hpp>
#include <cstdint>
#include <memory>

#include "gyrocal/api/result.hpp"
#include "gyrocal/http/backend.hpp"
#include "gyrocal/http/config.hpp"

namespace gyrocal::http {

class HttpServer {
  public:
    HttpServer(boost::asio::io_context& io, HttpConfig config, Backend& backend);
    ~HttpServer();
    HttpServer(const HttpServer&) = delete;
    HttpServer& operator=(const HttpServer&) = delete;

    // Loads the TLS files and binds; an error names the address or the file.
    Result<void> listen();
    // The port bound (the configured one, or the one the kernel chose for 0).
    std::uint16_t port() const;
    // Closes the listener and every connection.
    void stop();

    // The listener, its connections and their counts: shared with each connection, which may
    // outlive a stop() by a pending handler. Opaque here, so Beast stays in the .cpp.
    struct Impl;

  private:
    std::shared_ptr<Impl> impl_;
};

// The dashboard page (daemon/http/assets/dashboard.html), embedded at build time.
std::string_view dashboard_html();

}  // namespace gyrocal::http
