#pragma once
// The version banner gyrocald sends as the first line of every connection, as gpsd does:
//   {"class":"VERSION","release":"0.1.0","proto_major":1,"proto_minor":0}
// A client speaks to a daemon whose proto_major equals its own; proto_minor only adds
// (new verbs, fields, event kinds), so an older minor on either side is compatible.

#include <string>
#include <string_view>

#include "gyrocal/api/result.hpp"

namespace gyrocal::control {

inline constexpr int kProtoMajor = 1;
inline constexpr int kProtoMinor = 0;

struct Version {
    std::string release;  // the daemon's release, e.g. "0.1.0"
    int proto_major = kProtoMajor;
    int proto_minor = kProtoMinor;

    bool operator==(const Version&) const = default;
};

// This build's banner: the project release and kProtoMajor.kProtoMinor.
Version current_version();

// The banner line, '\n'-terminated.
std::string encode_banner(const Version& version);

// A banner line (with or without its '\n'). Errc::protocol when it is not JSON, not a VERSION
// object, or a field is missing or of the wrong type.
Result<Version> parse_banner(std::string_view line);

// A client of this build can talk to a daemon announcing `server`.
bool compatible(const Version& server);

}  // namespace gyrocal::control
