#include "gyrocal/api/yaml_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "gyrocal/api/file_io.hpp"
#include "gyrocal/api/key_census.hpp"

namespace gyrocal {

namespace {

// Refuses a text longer than kMaxYamlFileBytes at the first byte beyond the limit, so the
// message has a line and column like every other.
[[noreturn]] void refuse_size(std::string_view text, const std::string& file, std::uintmax_t size) {
    refuse_file_size(text, file, size, kMaxYamlFileBytes, "a YAML file");
}

class LimitExceeded : public std::runtime_error {
  public:
    LimitExceeded(const YAML::Mark& mark, const std::string& message)
        : std::runtime_error(message), mark_(mark) {}
    const YAML::Mark& mark() const { return mark_; }

  private:
    YAML::Mark mark_;
};

// Walks the parser's events as a walk of the tree would, with every alias expanded, without
// building or expanding anything: nesting depth and node count, each alias counted as the
// size of its anchored node. So an alias bomb is refused at the alias that crosses
// kMaxYamlNodes in time and memory linear in the text, and an alias inside its own anchored
// node (a cycle: yaml-cpp builds it, and a walk would never end) is refused too.
class LimitChecker : public YAML::EventHandler {
  public:
    void OnDocumentStart(const YAML::Mark&) override {}
    void OnDocumentEnd() override {}
    void OnAnchor(const YAML::Mark&, const std::string& name) override { next_name_ = name; }
    void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { leaf(mark, anchor); }
    void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  const std::string&) override {
        leaf(mark, anchor);
    }
    void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
        const std::string name = anchor < names_.size() ? names_[anchor] : std::string{};
        if (anchor >= sizes_.size() || sizes_[anchor] == kOpen) {
            throw LimitExceeded(
                mark, "the alias *" + name + " is inside the node it names: a cycle no walk ends");
        }
        add(mark, sizes_[anchor], &name);
    }
    void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                         YAML::EmitterStyle::value) override {
        open(mark, anchor);
    }
    void OnSequenceEnd() override { close(); }
    void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                    YAML::EmitterStyle::value) override {
        open(mark, anchor);
    }
    void OnMapEnd() override { close(); }

  private:
    static constexpr std::size_t kOpen = std::numeric_limits<std::size_t>::max();

    struct Frame {
        YAML::anchor_t anchor = YAML::NullAnchor;
        std::size_t size = 1;  // this collection and everything in it, aliases expanded
    };

    void name(YAML::anchor_t anchor, std::size_t size) {
        if (anchor == YAML::NullAnchor) {
            return;
        }
        if (anchor >= sizes_.size()) {
            sizes_.resize(anchor + 1, 0);
            names_.resize(anchor + 1);
        }
        sizes_[anchor] = size;
        names_[anchor] = std::exchange(next_name_, {});
    }
    // Counts `size` more nodes of the expanded document: one node, or an alias's.
    void add(const YAML::Mark& mark, std::size_t size, const std::string* alias = nullptr) {
        total_ += size;
        if (total_ > kMaxYamlNodes) {
            const std::string limit =
                "more than the limit of " + std::to_string(kMaxYamlNodes) + " YAML nodes";
            throw LimitExceeded(mark, alias == nullptr
                                          ? "the document has " + limit
                                          : "the alias *" + *alias + " (" + std::to_string(size) +
                                                " nodes) expands the document to " + limit +
                                                ": a walk visits an alias's nodes each time");
        }
        if (!frames_.empty()) {
            frames_.back().size += size;
        }
    }
    void leaf(const YAML::Mark& mark, YAML::anchor_t anchor) {
        name(anchor, 1);
        add(mark, 1);
    }
    void open(const YAML::Mark& mark, YAML::anchor_t anchor) {
        if (frames_.size() >= static_cast<std::size_t>(kMaxYamlDepth)) {
            throw LimitExceeded(mark, "YAML nesting deeper than the limit of " +
                                          std::to_string(kMaxYamlDepth) + " levels");
        }
        name(anchor, kOpen);
        add(mark, 1);
        frames_.push_back(Frame{anchor, 1});
    }
    void close() {
        const Frame done = frames_.back();
        frames_.pop_back();
        if (done.anchor != YAML::NullAnchor) {
            sizes_[done.anchor] = done.size;
        }
        if (!frames_.empty()) {
            frames_.back().size += done.size - 1;  // its own node was counted at its start
        }
    }

    std::vector<Frame> frames_;
    std::vector<std::size_t> sizes_;  // by anchor: its node's expanded size, kOpen until closed
    std::vector<std::string> names_;
    std::string next_name_;
    std::size_t total_ = 0;
};

}  // namespace

SourceLocation yaml_location(const std::string& file, const YAML::Mark& mark) {
    // yaml-cpp marks are 0-based; −1 means unknown.
    return {file, mark.line >= 0 ? mark.line + 1 : 0, mark.column >= 0 ? mark.column + 1 : 0};
}

YAML::Node parse_yaml(std::string_view text, const std::string& file) {
    if (text.size() > kMaxYamlFileBytes) {
        refuse_size(text, file, text.size());
    }
    try {
        // Two passes: the limits on the parser's events first, then the tree, which is only
        // built when it is small and acyclic.
        std::istringstream in{std::string{text}};
        YAML::Parser parser(in);
        LimitChecker checker;
        parser.HandleNextDocument(checker);
        return YAML::Load(std::string{text});
    } catch (const LimitExceeded& e) {
        throw InputError(Diagnostic{yaml_location(file, e.mark()), "", e.what()});
    } catch (const YAML::ParserException& e) {
        throw InputError(Diagnostic{yaml_location(file, e.mark), "", "YAML syntax: " + e.msg});
    }
}

std::string read_yaml_text(const std::string& path) {
    return read_text_file(path, kMaxYamlFileBytes, "a YAML file");
}

YAML::Node load_yaml_file(const std::string& path) {
    return parse_yaml(read_yaml_text(path), path);
}

YamlMapReader::YamlMapReader(YAML::Node map, std::string prefix, std::string file,
                             DiagnosticSink& sink)
    : map_(std::move(map)), prefix_(std::move(prefix)), file_(std::move(file)), sink_(&sink) {
    if (map_.IsDefined() && !map_.IsNull() && !map_.IsMap()) {
        valid_ = false;
        sink_->add(yaml_location(file_, map_.Mark()), prefix_, "expected a mapping of keys");
    }
}

std::string YamlMapReader::field(std::string_view key) const {
    return prefix_.empty() ? std::string{key} : prefix_ + "." + std::string{key};
}

bool YamlMapReader::has(std::string_view key) const {
    return valid_ && map_.IsMap() && map_[std::string{key}].IsDefined();
}

void YamlMapReader::error(std::string_view key, const std::string& message) {
    const YAML::Node node = has(key) ? map_[std::string{key}] : map_;
    sink_->add(yaml_location(file_, node.Mark()), field(key), message);
}

YAML::Node YamlMapReader::scalar(std::string_view key) {
    known_.emplace(key);
    if (!has(key)) {
        return YAML::Node{YAML::NodeType::Undefined};
    }
    YAML::Node node = map_[std::string{key}];
    if (!node.IsScalar()) {
        sink_->add(yaml_location(file_, node.Mark()), field(key), "expected a single value");
        return YAML::Node{YAML::NodeType::Undefined};
    }
    return node;
}

std::optional<double> YamlMapReader::number(std::string_view key, double min, double max) {
    const YAML::Node node = scalar(key);
    if (!node.IsDefined()) {
        return std::nullopt;
    }
    double v = 0.0;
    if (!YAML::convert<double>::decode(node, v) || !std::isfinite(v)) {
        sink_->add(yaml_location(file_, node.Mark()), field(key),
                   "expected a number, got '" + node.Scalar() + "'");
        return std::nullopt;
    }
    if (v < min || v > max) {
        std::ostringstream range;
        range << "value " << node.Scalar() << " out of range [" << min << ", " << max << "]";
        sink_->add(yaml_location(file_, node.Mark()), field(key), range.str());
        return std::nullopt;
    }
    return v;
}

std::optional<std::int64_t> YamlMapReader::integer(std::string_view key, std::int64_t min,
                                                   std::int64_t max) {
    const YAML::Node node = scalar(key);
    if (!node.IsDefined()) {
        return std::nullopt;
    }
    std::int64_t v = 0;
    if (!YAML::convert<std::int64_t>::decode(node, v)) {
        sink_->add(yaml_location(file_, node.Mark()), field(key),
                   "expected an integer, got '" + node.Scalar() + "'");
        return std::nullopt;
    }
    if (v < min || v > max) {
        sink_->add(yaml_location(file_, node.Mark()), field(key),
                   "value " + node.Scalar() + " out of range [" + std::to_string(min) + ", " +
                       std::to_string(max) + "]");
        return std::nullopt;
    }
    return v;
}

std::optional<bool> YamlMapReader::boolean(std::string_view key) {
    const YAML::Node node = scalar(key);
    if (!node.IsDefined()) {
        return std::nullopt;
    }
    bool v = false;
    if (!YAML::convert<bool>::decode(node, v)) {
        sink_->add(yaml_location(file_, node.Mark()), field(key),
                   "expected true or false, got '" + node.Scalar() + "'");
        return std::nullopt;
    }
    return v;
}

std::optional<std::string> YamlMapReader::string(std::string_view key) {
    const YAML::Node node = scalar(key);
    if (!node.IsDefined()) {
        return std::nullopt;
    }
    return node.Scalar();
}

std::optional<std::string> YamlMapReader::word(std::string_view key,
                                               const std::vector<std::string>& allowed) {
    const YAML::Node node = scalar(key);
    if (!node.IsDefined()) {
        return std::nullopt;
    }
    for (const auto& a : allowed) {
        if (node.Scalar() == a) {
            return a;
        }
    }
    std::string list;
    for (const auto& a : allowed) {
        list += (list.empty() ? "" : ", ") + a;
    }
    sink_->add(yaml_location(file_, node.Mark()), field(key),
               "unknown value '" + node.Scalar() + "' (expected one of: " + list + ")");
    return std::nullopt;
}

YamlMapReader YamlMapReader::child(std::string_view key) {
    known_.emplace(key);
    if (!has(key)) {
        return YamlMapReader{YAML::Node{YAML::NodeType::Undefined}, field(key), file_, *sink_};
    }
    return YamlMapReader{map_[std::string{key}], field(key), file_, *sink_};
}

void YamlMapReader::skip(std::string_view key) {
    known_.emplace(key);
}

namespace {
KeyCensus& key_census() {
    static KeyCensus census;
    return census;
}
}  // namespace

void set_key_census(KeyCensus census) {
    key_census() = std::move(census);
}

void report_key_census(const std::string& mapping, const std::vector<std::string>& keys) {
    if (key_census()) {
        key_census()(mapping, keys);
    }
}

void YamlMapReader::reject_unknown() {
    // Before the mapping is looked at: an absent section's reader knows its keys all the same.
    if (key_census()) {
        key_census()(prefix_, std::vector<std::string>(known_.begin(), known_.end()));
    }
    if (!valid_ || !map_.IsMap()) {
        return;
    }
    std::set<std::string, std::less<>> seen;
    for (const auto& kv : map_) {
        const std::string key = kv.first.Scalar();
        if (!seen.insert(key).second) {
            // yaml-cpp keeps the first of two equal keys; a silent choice is no choice.
            sink_->add(yaml_location(file_, kv.first.Mark()), field(key), "duplicate key");
        } else if (known_.find(key) == known_.end()) {
            sink_->add(yaml_location(file_, kv.first.Mark()), field(key), "unknown key");
        }
    }
}

}  // namespace gyrocal
