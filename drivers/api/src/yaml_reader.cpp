#include "gyrocal/api/yaml_reader.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace gyrocal {

SourceLocation yaml_location(const std::string& file, const YAML::Mark& mark) {
    // yaml-cpp marks are 0-based; −1 means unknown.
    return {file, mark.line >= 0 ? mark.line + 1 : 0, mark.column >= 0 ? mark.column + 1 : 0};
}

YAML::Node parse_yaml(std::string_view text, const std::string& file) {
    try {
        return YAML::Load(std::string{text});
    } catch (const YAML::ParserException& e) {
        throw InputError(Diagnostic{yaml_location(file, e.mark), "", "YAML syntax: " + e.msg});
    }
}

YAML::Node load_yaml_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw InputError(
            Diagnostic{{path, 0, 0}, "", std::string{"cannot open: "} + std::strerror(errno)});
    }
    std::ostringstream text;
    text << in.rdbuf();
    return parse_yaml(text.str(), path);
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

void YamlMapReader::reject_unknown() {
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
