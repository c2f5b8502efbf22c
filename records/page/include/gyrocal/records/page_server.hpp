#pragma once
// The laboratory's records page (issue 26 item 3; docs/records.md "The page"): the registers
// of registers.hpp, read-only, over HTTP on a loopback address, served by
// `gyrocal-archive serve`. The page itself (GET /) is one self-contained file that requests
// nothing from another origin; its API (GET /api/records/...) answers the registers' JSON to a
// bearer token of scope `records` (the console's token scheme, daemon/tokens): 401 without
// one, 403 for a token of another scope.
//
// Routes: /api/records/certificates?number=&serial=&customer=&since=&until=&station=,
// /api/records/instrument?serial=, /api/records/standards?due_before=,
// /api/records/used-by?serial=&since=, /api/records/document?number=&station=&version=&xml=1.
//
// Lifecycle: listen() binds, run() serves one request at a time on the calling thread until
// stop() (from any thread). A quality manager's page, not a public site: one connection at a
// time is enough, and a request is read in at most kMaxRequestBytes.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

namespace gyrocal::records {

struct PageConfig {
    std::string address = "127.0.0.1";  // loopback only: refused otherwise
    std::uint16_t port = 8471;          // 0: the kernel chooses
    std::filesystem::path tokens;       // the tokens file (tokens of scope records)
    std::string conninfo;               // the archive's database
};

class PageServer {
  public:
    explicit PageServer(PageConfig config);
    ~PageServer();
    PageServer(const PageServer&) = delete;
    PageServer& operator=(const PageServer&) = delete;

    // Reads the tokens file, connects to the database and binds; false and `error` on a
    // failure (a non-loopback address, the port taken, the database unreachable).
    bool listen(std::string& error);
    std::uint16_t port() const;
    // Serves until stop().
    void run();
    void stop();

    struct Impl;

  private:
    std::unique_ptr<Impl> impl_;
};

// The page (records/page/assets/records.html), embedded at build time.
std::string_view records_html();

}  // namespace gyrocal::records
