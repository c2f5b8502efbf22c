#include "gyrocal/control/banner.hpp"

#include <limits>

#include "gyrocal/control/wire.hpp"

namespace gyrocal::control {

namespace {

// A non-negative integer that fits an int, or nothing.
bool read_proto_number(const Json& object, const char* name, int& out) {
    const auto it = object.find(name);
    if (it == object.end() || !it->is_number_integer()) {
        return false;
    }
    const auto value = it->get<long long>();
    if (value < 0 || value > std::numeric_limits<int>::max()) {
        return false;
    }
    out = static_cast<int>(value);
    return true;
}

}  // namespace

Version current_version() {
    return Version{GYROCAL_RELEASE, kProtoMajor, kProtoMinor};
}

std::string encode_banner(const Version& version) {
    Json banner = Json::object();
    banner["class"] = "VERSION";
    banner["release"] = version.release;
    banner["proto_major"] = version.proto_major;
    banner["proto_minor"] = version.proto_minor;
    return to_line(banner);
}

Result<Version> parse_banner(std::string_view line) {
    const Json banner = Json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (banner.is_discarded()) {
        return make_error(Errc::protocol, "version banner is not JSON");
    }
    if (!banner.is_object()) {
        return make_error(Errc::protocol, "version banner is not a JSON object");
    }
    const auto cls = banner.find("class");
    if (cls == banner.end() || !cls->is_string() || cls->get<std::string>() != "VERSION") {
        return make_error(Errc::protocol, "version banner lacks \"class\":\"VERSION\"");
    }
    Version version;
    const auto release = banner.find("release");
    if (release == banner.end() || !release->is_string()) {
        return make_error(Errc::protocol, "version banner field 'release' must be a string");
    }
    version.release = release->get<std::string>();
    if (!read_proto_number(banner, "proto_major", version.proto_major)) {
        return make_error(Errc::protocol,
                          "version banner field 'proto_major' must be a non-negative integer");
    }
    if (!read_proto_number(banner, "proto_minor", version.proto_minor)) {
        return make_error(Errc::protocol,
                          "version banner field 'proto_minor' must be a non-negative integer");
    }
    return version;
}

bool compatible(const Version& server) {
    return server.proto_major == kProtoMajor;
}

}  // namespace gyrocal::control
