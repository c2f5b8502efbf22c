// gyrocald.yaml's `alerts:` section (docs/console.md "Alerts"): the values read, the defaults, and
// every error at file:line:column.
#include "gyrocal/alerts/config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/yaml_reader.hpp"

namespace gyrocal::alerts {
namespace {

using ::testing::HasSubstr;

AlertsConfig parse(const std::string& text) {
    const YAML::Node root = parse_yaml(text, "gyrocald.yaml");
    return parse_alerts(root["alerts"], "gyrocald.yaml");
}

std::vector<std::string> errors(const std::string& text) {
    try {
        parse(text);
    } catch (const InputError& e) {
        std::vector<std::string> out;
        for (const auto& d : e.diagnostics()) {
            out.push_back(d.describe());
        }
        return out;
    }
    ADD_FAILURE() << "expected an InputError for:\n" << text;
    return {};
}

TEST(AlertsConfig, ReadsEveryKey) {
    const auto c = parse(R"(alerts:
  on: [suspended, stall]
  prompt_after_min: 2.5
  stall_after_min: 30
  per_minute: 3
  webhooks:
    - { url: "http://127.0.0.1:9000/hook?x=1", timeout_s: 2 }
    - { url: "http://[::1]/h" }
    - { url: "http://alerts.lab" }
  commands:
    - { run: [/usr/local/bin/page-oncall, --quiet], timeout_s: 20 }
)");
    EXPECT_EQ(c.on, (std::set<std::string>{"suspended", "stall"}));
    EXPECT_DOUBLE_EQ(c.prompt_after_min, 2.5);
    EXPECT_DOUBLE_EQ(c.stall_after_min, 30.0);
    EXPECT_EQ(c.per_minute, 3U);
    ASSERT_EQ(c.webhooks.size(), 3U);
    EXPECT_EQ(c.webhooks[0].host, "127.0.0.1");
    EXPECT_EQ(c.webhooks[0].port, "9000");
    EXPECT_EQ(c.webhooks[0].target, "/hook?x=1");
    EXPECT_DOUBLE_EQ(c.webhooks[0].timeout_s, 2.0);
    EXPECT_EQ(c.webhooks[1].host, "::1");
    EXPECT_EQ(c.webhooks[1].port, "80");
    EXPECT_EQ(c.webhooks[1].target, "/h");
    EXPECT_DOUBLE_EQ(c.webhooks[1].timeout_s, 5.0);
    EXPECT_EQ(c.webhooks[2].host, "alerts.lab");
    EXPECT_EQ(c.webhooks[2].target, "/");
    ASSERT_EQ(c.commands.size(), 1U);
    EXPECT_EQ(c.commands[0].run,
              (std::vector<std::string>{"/usr/local/bin/page-oncall", "--quiet"}));
    EXPECT_DOUBLE_EQ(c.commands[0].timeout_s, 20.0);
}

TEST(AlertsConfig, Defaults) {
    const auto c = parse("alerts:\n  commands: [ { run: [/bin/true] } ]\n");
    EXPECT_EQ(c.on.size(), 7U);
    EXPECT_DOUBLE_EQ(c.prompt_after_min, 10.0);
    EXPECT_DOUBLE_EQ(c.stall_after_min, 15.0);
    EXPECT_EQ(c.per_minute, 5U);
    EXPECT_DOUBLE_EQ(c.commands[0].timeout_s, 10.0);
}

TEST(AlertsConfig, ErrorsAtFileLineColumn) {
    // Columns counted by hand: `  per_minute: 0` has its value at column 15.
    EXPECT_THAT(errors("alerts:\n  per_minute: 0\n  commands: [ { run: [/bin/true] } ]\n"),
                ::testing::ElementsAre(
                    "gyrocald.yaml:2:15: alerts.per_minute: value 0 out of range [1, 60]"));
    EXPECT_THAT(errors("alerts:\n  webhooks: [ { url: http://h/ } ]\n  colour: red\n"),
                ::testing::ElementsAre("gyrocald.yaml:3:3: alerts.colour: unknown key"));
    EXPECT_THAT(
        errors("alerts:\n  per_minute: 2\n  per_minute: 3\n  commands: [ { run: [/a] } ]\n"),
        ::testing::Contains("gyrocald.yaml:3:3: alerts.per_minute: duplicate key"));
    // "    - { url: https://x/ }": the value starts at column 14.
    const auto https = errors("alerts:\n  webhooks:\n    - { url: https://x/ }\n");
    ASSERT_EQ(https.size(), 1U);
    EXPECT_THAT(https[0], HasSubstr("gyrocald.yaml:3:14: alerts.webhooks[0].url: https:// "
                                    "webhooks are not supported"));
    EXPECT_THAT(errors("alerts:\n  webhooks: [ { url: \"http://h:0/\" } ]\n"),
                ::testing::ElementsAre(HasSubstr("gyrocald.yaml:2:22: alerts.webhooks[0].url: "
                                                 "the port must be 1 to 65535")));
    EXPECT_THAT(errors("alerts:\n  webhooks: [ { timeout_s: 1 } ]\n"),
                ::testing::ElementsAre(HasSubstr("alerts.webhooks[0].url: 'url' is required")));
    // "  commands: [ { run: [page-oncall] } ]": page-oncall at column 23.
    EXPECT_THAT(errors("alerts:\n  commands: [ { run: [page-oncall] } ]\n"),
                ::testing::ElementsAre(HasSubstr("gyrocald.yaml:2:23: alerts.commands[0].run: "
                                                 "the program must be an absolute path")));
    // An empty program word is not an absolute path either (it has no first character to look at).
    EXPECT_THAT(errors("alerts:\n  commands: [ { run: [\"\", /bin/true] } ]\n"),
                ::testing::ElementsAre(HasSubstr("gyrocald.yaml:2:23: alerts.commands[0].run: "
                                                 "the program must be an absolute path")));
    EXPECT_THAT(errors("alerts:\n  commands: [ { run: /bin/true } ]\n"),
                ::testing::ElementsAre(HasSubstr("alerts.commands[0].run: expected a list")));
    // "  on: [suspended, lunch]": 2 spaces, "on: [" to column 7, "suspended" 8..16, ", " 17..18,
    // so lunch at column 19.
    EXPECT_THAT(errors("alerts:\n  on: [suspended, lunch]\n  commands: [ { run: [/a] } ]\n"),
                ::testing::ElementsAre(HasSubstr("gyrocald.yaml:2:19: alerts.on: unknown alert "
                                                 "kind 'lunch' (expected one of: suspended,")));
    EXPECT_THAT(errors("alerts:\n  on: [fault, fault]\n  commands: [ { run: [/a] } ]\n"),
                ::testing::ElementsAre(HasSubstr("'fault' is listed twice")));
    EXPECT_THAT(errors("alerts:\n  on: [fault]\n"),
                ::testing::ElementsAre("gyrocald.yaml:2:3: alerts: alerts: needs at least one "
                                       "webhook or command"));
    EXPECT_THAT(errors("alerts: 5\n"), ::testing::ElementsAre(HasSubstr("gyrocald.yaml:1:9")));
}

TEST(AlertsConfig, AtMostSixteenOfEach) {
    std::string text = "alerts:\n  commands:\n";
    for (int i = 0; i < 17; ++i) {
        text += "    - { run: [/bin/true] }\n";
    }
    EXPECT_THAT(errors(text),
                ::testing::ElementsAre(HasSubstr("alerts.commands: 17 commands: at most 16")));
}

TEST(AlertsConfig, SplitsUrls) {
    Webhook w;
    std::string why;
    EXPECT_TRUE(split_url("http://example.org:8080", w, why));
    EXPECT_EQ(w.host, "example.org");
    EXPECT_EQ(w.port, "8080");
    EXPECT_EQ(w.target, "/");
    EXPECT_TRUE(split_url("http://h?q=1#frag", w, why));
    EXPECT_EQ(w.target, "/?q=1");
    EXPECT_FALSE(split_url("http://user:pw@h/", w, why));
    EXPECT_FALSE(split_url("http://h /", w, why));
    EXPECT_FALSE(split_url("ftp://h/", w, why));
    EXPECT_FALSE(split_url("http://[::1/", w, why));
    EXPECT_FALSE(split_url("http://:80/", w, why));
    EXPECT_FALSE(split_url("http://h:99999/", w, why));
}

}  // namespace
}  // namespace gyrocal::alerts
