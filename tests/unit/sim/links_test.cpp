// The simulator's link table (sim/links) against what was written without it: the server keys
// of the shipped station file (config/sim.yaml) and the headers of the committed captures
// (tests/data/captures/k-short, recorded by gyrocal-sim --record), plus the table's lookups.

#include "gyrocal/sim/links.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>

namespace gyrocal::sim {
namespace {

const std::filesystem::path kSource = GYROCAL_SOURCE_DIR;

std::set<std::string> table_names() {
    std::set<std::string> names;
    for (const LinkInfo& l : kLinks) {
        names.emplace(l.name);
    }
    return names;
}

TEST(SimLinks, TheShippedStationNamesEveryLinkAsAServer) {
    const YAML::Node servers =
        YAML::LoadFile((kSource / "config/sim.yaml").string())["sim"]["servers"];
    std::set<std::string> keys;
    for (const auto& kv : servers) {
        const auto key = kv.first.as<std::string>();
        // The two keys of sim.servers that are not a link: the bind address and the
        // turntable's Modbus unit id, shared by its TCP and RTU servers.
        if (key != "bind" && key != "turntable_unit_id") {
            keys.insert(key);
        }
    }
    EXPECT_EQ(keys, table_names());
}

// "# key: value" lines of a capture's header.
std::map<std::string, std::string> header_of(const std::filesystem::path& file) {
    std::map<std::string, std::string> h;
    std::ifstream in(file);
    for (std::string line; std::getline(in, line) && line != "#";) {
        const auto colon = line.find(": ");
        if (line.starts_with("# ") && colon != std::string::npos) {
            h[line.substr(2, colon - 2)] = line.substr(colon + 2);
        }
    }
    return h;
}

TEST(SimLinks, TheCommittedCapturesAgreeWithTheirRows) {
    int seen = 0;
    for (const auto& e :
         std::filesystem::directory_iterator(kSource / "tests/data/captures/k-short")) {
        if (e.path().extension() != ".capture") {
            continue;
        }
        ++seen;
        const auto h = header_of(e.path());
        const LinkInfo* row = find_link(h.at("link"));
        ASSERT_NE(row, nullptr) << e.path();
        EXPECT_EQ(row->device, h.at("device")) << e.path();
        EXPECT_EQ(row->protocol, h.at("protocol")) << e.path();
        EXPECT_TRUE(row->recordable) << e.path();
        // The file is named for its link (CaptureWriter: DIR/<link>.capture).
        EXPECT_EQ(e.path().stem().string(), row->name);
    }
    EXPECT_EQ(seen, 2);  // modbus_tcp and can: the two links a tap can stand in front of
}

TEST(SimLinks, SixRowsFoundByNameInEnumOrder) {
    ASSERT_EQ(kLinks.size(), 6U);
    EXPECT_EQ(link_names(), "modbus_tcp, modbus_rtu, line, serial_gyro, env_rtu, can");
    for (const LinkInfo& l : kLinks) {
        EXPECT_EQ(find_link(l.name), &l);
        EXPECT_EQ(&link_info(l.link), &l);
        EXPECT_EQ(link_name(l.link), l.name);
    }
    EXPECT_EQ(find_link("usb"), nullptr);
    EXPECT_EQ(find_link(""), nullptr);
    EXPECT_EQ(find_link("modbus-tcp"), nullptr);  // the protocol, not the link's name
}

TEST(SimLinks, EndpointKindsAndServers) {
    EXPECT_EQ(link_info(Link::modbus_tcp).endpoint, EndpointKind::tcp);
    EXPECT_EQ(link_info(Link::can).endpoint, EndpointKind::can);
    int ptys = 0;
    int modbus_rtu = 0;
    for (const LinkInfo& l : kLinks) {
        ptys += l.endpoint == EndpointKind::pty ? 1 : 0;
        modbus_rtu += l.server == ServerKind::modbus_rtu ? 1 : 0;
        // A pty has one end: nothing can stand between the driver and the server.
        EXPECT_EQ(l.recordable, l.endpoint != EndpointKind::pty) << l.name;
    }
    EXPECT_EQ(ptys, 4);        // modbus_rtu, line, serial_gyro, env_rtu
    EXPECT_EQ(modbus_rtu, 2);  // the turntable's and the environment sensor's
}

TEST(PerLink, IndexedByLinkAndFoundByName) {
    PerLink<int> p = per_link(7);
    for (const int v : p.values) {
        EXPECT_EQ(v, 7);
    }
    p[Link::line] = 3;
    EXPECT_EQ(p.values[2], 3);  // line is the third row
    if (int* env = p.find("env_rtu"); env != nullptr) {
        *env = 5;
    } else {
        FAIL() << "find(\"env_rtu\") found nothing";
    }
    EXPECT_EQ(p[Link::env_rtu], 5);
    EXPECT_EQ(p.find("usb"), nullptr);
}

}  // namespace
}  // namespace gyrocal::sim
