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
// `stop` is set (from a signal handler or another thread; looked at every 200 ms). A quality
// manager's page, not a public site: one connection at a time is enough, and a request is read in
// at most kMaxRequestBytes.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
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
    // Serves until `stop`.
    void run(const std::atomic<bool>& stop);

    struct Impl;

  private:
    std::unique_ptr<Impl> impl_;
};

// The page (records/page/assets/records.html), embedded at build time.
std::string_view records_html();

// `gyrocal-archive serve [--listen ADDR:PORT] [--tokens FILE]`: the page on the archive's
// database until `stop`; prints "records page on http://ADDR:PORT/" once listening. Exit 0, 1
// when it cannot listen, 2 for a bad --listen.
int serve_records(const std::string& listen, const std::filesystem::path& tokens,
                  const std::string& conninfo, const std::atomic<bool>& stop, std::ostream& out,
                  std::ostream& err);

// `gyrocal-archive token create --name NAME [--tokens FILE]`: a token of scope records, printed
// alone on `out`, once (the file keeps its salted hash, as the console's). `token revoke
// --name NAME` removes it. Exit 0, 1 refused (a bad or taken name, the file unwritable).
int records_token(const std::string& verb, const std::string& name,
                  const std::filesystem::path& tokens, std::ostream& out, std::ostream& err);

}  // namespace gyrocal::records
