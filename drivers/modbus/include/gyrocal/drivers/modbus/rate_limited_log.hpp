#pragma once
// A log that says a repeated message once per interval and then how many it held back, so a
// link failing every poll does not flood the journal (STYLE "Errors and ownership"). Messages
// go to stderr unless a sink is given (tests). Time is the station clock's. Not thread-safe:
// one per link, used by the link's thread.

#include <functional>
#include <map>
#include <string>
#include <string_view>

#include "gyrocal/api/clock.hpp"

namespace gyrocal::drivers::modbus {

class RateLimitedLog {
  public:
    using Sink = std::function<void(const std::string&)>;

    RateLimitedLog(Clock& clock, Clock::duration interval, Sink sink = {});

    // Logs `message` unless a message with the same `key` was logged less than the interval
    // ago; the next one logged for the key says how many were held back. True when logged.
    bool log(std::string_view key, const std::string& message);

  private:
    struct Entry {
        Clock::time_point last;
        unsigned held_back = 0;
    };
    Clock& clock_;
    Clock::duration interval_;
    Sink sink_;
    std::map<std::string, Entry, std::less<>> entries_;
};

}  // namespace gyrocal::drivers::modbus
