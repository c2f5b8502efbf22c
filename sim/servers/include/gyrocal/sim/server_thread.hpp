#pragma once
// One protocol server's thread: polls its descriptors and a stop descriptor, so stop() ends
// it at once whatever it is waiting for.

#include <atomic>
#include <thread>

namespace gyrocal::sim {

class ServerThread {
  public:
    ServerThread();
    ServerThread(const ServerThread&) = delete;
    ServerThread& operator=(const ServerThread&) = delete;
    virtual ~ServerThread();

    void start();
    void stop();  // idempotent; joins

  protected:
    // The server's loop body: wait (poll, including stop_fd()) and serve. Return false to end.
    virtual bool serve_once() = 0;
    int stop_fd() const { return stop_fd_; }
    // Waits `ms` of real time, returning early (false) when the server is being stopped: an
    // injected delay must never hold up stop().
    bool pause_ms(int ms) const;
    bool stopping() const { return stopping_.load(); }

  private:
    int stop_fd_ = -1;
    std::atomic<bool> stopping_{false};
    std::thread thread_;
};

}  // namespace gyrocal::sim
