// The capture format (sim/capture): what the writer writes the parser reads back, and every
// malformed line is refused at file:line:column with the limit or the grammar it breaks.

#include "gyrocal/sim/capture.hpp"

#include <gtest/gtest.h>

#include <string>

#include "gyrocal/api/diagnostic.hpp"

namespace gyrocal::sim {
namespace {

const std::string kHeader =
    "# gyrocal capture 1\n"
    "# device: turntable\n"
    "# protocol: modbus-tcp\n"
    "# link: modbus_tcp\n"
    "# endpoint: tcp 127.0.0.1:0\n"
    "# date: 2026-01-05T10:00:00Z\n"
    "# config: sim.yaml\n"
    "# config_sha256: " +
    std::string(64, 'a') +
    "\n"
    "# gyrocal: 0.3.0\n"
    "# clock: real\n"
    "#\n";

// The first diagnostic of parsing `text`, as "file:line:column: field: message".
std::string first_error(const std::string& text) {
    try {
        parse_capture(text, "t.capture");
    } catch (const InputError& e) {
        return e.diagnostics().front().describe();
    }
    return "(parsed)";
}

TEST(Capture, ParsesRecordsAndKeepsWhereEachWasRead) {
    const Capture c = parse_capture(kHeader +
                                        "+ 0.000000 1\n"
                                        "> 0.001210 1 000100000006\n"
                                        "# a comment\n"
                                        "\n"
                                        "< 0.001342 1 00ff\n"
                                        "- 0.918234 1 host\n",
                                    "t.capture");
    EXPECT_EQ(c.header.link, "modbus_tcp");
    EXPECT_EQ(c.header.clock, "real");
    ASSERT_EQ(c.records.size(), 4U);
    EXPECT_EQ(c.records[1].direction, CaptureDirection::to_device);
    EXPECT_EQ(c.records[1].t_ns, 1'210'000);
    EXPECT_EQ(c.records[1].bytes, (std::vector<std::uint8_t>{0, 1, 0, 0, 0, 6}));
    EXPECT_EQ(c.records[1].line, 13);    // 11 header lines, then `+`
    EXPECT_EQ(c.records[1].column, 14);  // "> 0.001210 1 " is 13 characters
    EXPECT_EQ(c.records[2].bytes, (std::vector<std::uint8_t>{0x00, 0xff}));
    EXPECT_FALSE(c.records[3].by_device);
}

TEST(Capture, WhatTheWriterWritesReadsBack) {
    CaptureHeader h;
    h.device = "gyro";
    h.protocol = "can";
    h.link = "can";
    h.endpoint = "unix";
    h.date = "2026-01-05T10:00:00Z";
    h.config = "tests/data/captures/k-short/sim.yaml";
    h.config_sha256 = std::string(64, '0');
    h.gyrocal = "0.3.0";
    h.clock = "scaled 100";
    std::string text = format_capture_header(h);
    CaptureRecord open{CaptureDirection::opened, 5, 1, {}, false, 0, 0};
    CaptureRecord big{CaptureDirection::to_host, 1'000'000'001, 1, {}, false, 0, 0};
    big.bytes.assign(kMaxCaptureChunkBytes + 3, 0xab);  // two lines
    CaptureRecord closed{CaptureDirection::closed, 2'000'000'000, 1, {}, true, 0, 0};
    text +=
        format_capture_record(open) + format_capture_record(big) + format_capture_record(closed);
    const Capture c = parse_capture(text, "w.capture");
    EXPECT_EQ(c.header.config, h.config);
    EXPECT_EQ(c.header.clock, "scaled 100");
    ASSERT_EQ(c.records.size(), 4U);
    EXPECT_EQ(c.records[0].t_ns, 5);
    EXPECT_EQ(c.records[1].bytes.size(), kMaxCaptureChunkBytes);
    EXPECT_EQ(c.records[2].bytes.size(), 3U);
    EXPECT_EQ(c.records[2].t_ns, 1'000'000'001);
    EXPECT_TRUE(c.records[3].by_device);
}

TEST(Capture, EveryMalformedLineIsNamedAtItsColumn) {
    const std::string ok = kHeader + "+ 0.5 1\n";
    // Line 13 is the record under test. "> 1.0 1 " is 8 characters: bytes start at column 9.
    EXPECT_EQ(first_error(ok + "> 1.0 1 0g\n"), "t.capture:13:10: bytes: not a hex digit");
    EXPECT_EQ(first_error(ok + "> 1.0 1 abc\n"),
              "t.capture:13:9: bytes: expected the bytes in hex: an even number of digits, 2 to "
              "2048");
    EXPECT_EQ(first_error(ok + "> x 1 00\n").substr(0, 21), "t.capture:13:3: time:");
    EXPECT_EQ(first_error(ok + "> 0.1 1 00\n"),
              "t.capture:13:3: time: goes back from the line before (12)");
    EXPECT_EQ(first_error(ok + "> 1.0 2 00\n"),
              "t.capture:13:7: connection: connection 2 is not open yet");
    EXPECT_EQ(first_error(ok + "> 1.0 01 00\n").substr(0, 27), "t.capture:13:7: connection:");
    EXPECT_EQ(first_error(ok + "* 1.0 1 00\n").substr(0, 17), "t.capture:13:1: e");
    EXPECT_EQ(first_error(ok + "- 1.0 1 both\n"),
              "t.capture:13:9: expected who closed the connection: host or device");
    EXPECT_EQ(first_error(ok + "> 1.0 1 \n"), "t.capture:13:9: a trailing space");
    EXPECT_EQ(first_error(ok + "> 1.0 1 0\x01\n").substr(0, 16), "t.capture:13:10:");
    EXPECT_EQ(first_error(ok + "- 1.0 1 host\n> 2.0 1 00\n"),
              "t.capture:14:7: connection: connection 1 is closed already");
    // 10 digits of seconds would overflow the nanoseconds.
    EXPECT_EQ(first_error(ok + "> 1234567890.0 1 00\n").substr(0, 21), "t.capture:13:3: time:");
}

TEST(Capture, TheHeaderIsCheckedWhole) {
    EXPECT_EQ(first_error(""), "t.capture:1:1: empty: a capture starts with '# gyrocal capture 1'");
    EXPECT_EQ(first_error("# gyrocal capture 2\n"),
              "t.capture:1:19: format version '2'; this program reads 1");
    std::string h = kHeader;
    h.replace(h.find("link: modbus_tcp"), 16, "link: modbus_xyz");
    EXPECT_EQ(first_error(h).substr(0, 21), "t.capture:4:9: link: ");
    std::string d = kHeader;
    d.replace(d.find("2026-01-05T10:00:00Z"), 20, "2026-01-05 10:00:00Z");
    EXPECT_EQ(first_error(d), "t.capture:6:9: date: expected YYYY-MM-DDTHH:MM:SSZ (UTC)");
    std::string e = kHeader;
    e.replace(e.find("tcp 127.0.0.1:0"), 15, "tcp 127.0.0.1:x");
    EXPECT_EQ(first_error(e).substr(0, 24), "t.capture:5:13: endpoint");
    EXPECT_EQ(first_error(kHeader.substr(0, kHeader.size() - 2)),
              "t.capture:10:1: the header never ends (a line '#' alone closes it)");
    std::string twice = kHeader;
    twice.insert(twice.find("# clock"), "# gyrocal: 0.3.1\n");
    EXPECT_EQ(first_error(twice), "t.capture:10:3: gyrocal: given twice (first at line 9)");
}

TEST(Capture, LimitsOfLineAndFileAreStatedAndKept) {
    const std::string ok = kHeader + "+ 0.5 1\n";
    EXPECT_EQ(first_error(ok + "> 1.0 1 " + std::string(kMaxCaptureLineBytes, '0') + "\n"),
              "t.capture:13:4097: line longer than the limit of 4096 characters");
    std::string huge(kMaxCaptureFileBytes + 1, '#');
    EXPECT_EQ(first_error(huge), "t.capture: longer than the limit of 16777216 bytes (16 MiB)");
    // A socket pair has one connection.
    std::string pair = kHeader;
    pair.replace(pair.find("device: turntable"), 17, "device: gyro");
    pair.replace(pair.find("protocol: modbus-tcp"), 20, "protocol: can");
    pair.replace(pair.find("link: modbus_tcp"), 16, "link: can");
    pair.replace(pair.find("tcp 127.0.0.1:0"), 15, "socketpair");
    EXPECT_EQ(first_error(pair + "+ 0.5 1\n+ 0.6 2\n"),
              "t.capture:13:7: connection: a socketpair endpoint has one connection");
}

}  // namespace
}  // namespace gyrocal::sim
