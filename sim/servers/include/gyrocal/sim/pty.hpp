#pragma once
// A pseudo-terminal pair standing in for a serial port: the simulator serves on the master
// side, a driver opens slave_path() as it would /dev/ttyUSB0.

#include <string>

namespace gyrocal::sim {

class Pty {
  public:
    Pty();  // throws std::system_error when no pty can be had
    Pty(const Pty&) = delete;
    Pty& operator=(const Pty&) = delete;
    ~Pty();

    int master() const { return master_; }
    const std::string& slave_path() const { return slave_path_; }
    // Hangs up: closes both sides, so the driver's reads see end of file or EIO.
    void hang_up();
    bool open() const { return master_ >= 0; }

  private:
    int master_ = -1;
    int slave_keepalive_ = -1;  // keeps the master readable while no driver has the slave open
    std::string slave_path_;
};

}  // namespace gyrocal::sim
