#include "gyrocal/api/protocol/register_map.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "yaml_support.hpp"

namespace gyrocal::protocol {

std::size_t word_count(RegisterType t) {
    switch (t) {
        case RegisterType::int16:
        case RegisterType::uint16:
            return 1;
        case RegisterType::int32:
        case RegisterType::uint32:
        case RegisterType::float32:
            return 2;
        case RegisterType::float64:
            return 4;
    }
    return 1;
}

std::string_view to_string(RegisterType t) {
    switch (t) {
        case RegisterType::int16:
            return "int16";
        case RegisterType::uint16:
            return "uint16";
        case RegisterType::int32:
            return "int32";
        case RegisterType::uint32:
            return "uint32";
        case RegisterType::float32:
            return "float32";
        case RegisterType::float64:
            return "float64";
    }
    return "unknown";
}

std::optional<RegisterType> parse_register_type(std::string_view text) {
    for (const auto t : {RegisterType::int16, RegisterType::uint16, RegisterType::int32,
                         RegisterType::uint32, RegisterType::float32, RegisterType::float64}) {
        if (text == to_string(t)) {
            return t;
        }
    }
    return std::nullopt;
}

std::string_view to_string(WordOrder order) {
    return order == WordOrder::big ? "big" : "little";
}

std::optional<WordOrder> parse_word_order(std::string_view text) {
    if (text == "big") {
        return WordOrder::big;
    }
    if (text == "little") {
        return WordOrder::little;
    }
    return std::nullopt;
}

int RegisterField::end_address() const {
    return address + static_cast<int>(word_count(type));
}

const RegisterField* RegisterMap::find(std::string_view field_name) const {
    for (const auto& f : fields) {
        if (f.name == field_name) {
            return &f;
        }
    }
    return nullptr;
}

const RegisterField& RegisterMap::at(std::string_view field_name) const {
    if (const auto* f = find(field_name)) {
        return *f;
    }
    throw std::out_of_range("register map '" + name + "' has no field '" + std::string{field_name} +
                            "'");
}

int RegisterMap::lowest_address() const {
    if (fields.empty()) {
        return 0;
    }
    return std::min_element(fields.begin(), fields.end(),
                            [](const auto& a, const auto& b) { return a.address < b.address; })
        ->address;
}

int RegisterMap::end_address() const {
    int end = 0;
    for (const auto& f : fields) {
        end = std::max(end, f.end_address());
    }
    return end;
}

// ---- loading ----

namespace {

constexpr int kAddressSpace = 65536;  // Modbus addresses 0..65535

using detail::location;

std::string words_text(const RegisterField& f) {
    const int last = f.end_address() - 1;
    return last == f.address
               ? "register " + std::to_string(f.address)
               : "registers " + std::to_string(f.address) + "-" + std::to_string(last);
}

// Reads the scalar at `key` of `entry`, or reports why it is not a scalar.
std::optional<std::string> scalar(const YAML::Node& entry, const char* key, const std::string& file,
                                  const std::string& field, detail::SortedSink& sink) {
    const YAML::Node node = entry[key];
    if (!node.IsDefined()) {
        return std::nullopt;
    }
    if (!node.IsScalar()) {
        sink.add(location(file, node.Mark()), field, std::string{key} + ": expected a scalar");
        return std::nullopt;
    }
    return node.Scalar();
}

void parse_entry(const YAML::Node& entry, std::size_t index, const std::string& file,
                 detail::SortedSink& sink, RegisterMap& map) {
    // Until the name is known, diagnostics name the entry by its position.
    std::string field = "registers[" + std::to_string(index) + "]";
    if (!entry.IsMap()) {
        sink.add(location(file, entry.Mark()), field,
                 "expected a mapping {name, address, type, ...}");
        return;
    }
    const std::size_t errors_before = sink.size();

    RegisterField f;
    f.where = location(file, entry.Mark());
    if (const YAML::Node n = entry["name"]; n.IsDefined() && n.IsScalar() && !n.Scalar().empty()) {
        f.name = n.Scalar();
        field = f.name;
    }

    static constexpr std::string_view kKeys[] = {"name",  "address", "type", "order",
                                                 "scale", "access",  "unit", "description"};
    for (const auto& kv : entry) {
        const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string{};
        if (std::find(std::begin(kKeys), std::end(kKeys), key) == std::end(kKeys)) {
            sink.add(location(file, kv.first.Mark()), field,
                     "unknown key '" + key +
                         "' (expected name, address, type, order, scale, access, unit, "
                         "description)");
        }
    }

    if (const YAML::Node n = entry["name"]; !n.IsDefined()) {
        sink.add(f.where, field, "missing 'name'");
    } else if (!n.IsScalar() || n.Scalar().empty()) {
        sink.add(location(file, n.Mark()), field, "name: expected a non-empty string");
    }

    const auto type_text = scalar(entry, "type", file, field, sink);
    if (!entry["type"].IsDefined()) {
        sink.add(f.where, field, "missing 'type'");
    } else if (type_text) {
        if (const auto t = parse_register_type(*type_text)) {
            f.type = *t;
        } else {
            sink.add(location(file, entry["type"].Mark()), field,
                     "unknown type '" + *type_text +
                         "' (expected int16, uint16, int32, uint32, float32, float64)");
        }
    }

    const auto address_text = scalar(entry, "address", file, field, sink);
    if (!entry["address"].IsDefined()) {
        sink.add(f.where, field, "missing 'address'");
    } else if (address_text) {
        const auto where = location(file, entry["address"].Mark());
        const auto a = detail::parse_integer(*address_text);
        const auto words = static_cast<std::int64_t>(word_count(f.type));
        if (!a) {
            sink.add(where, field, "address: expected an integer, got '" + *address_text + "'");
        } else if (*a < 0) {
            sink.add(where, field, "address: must not be negative, got " + *address_text);
        } else if (*a > kAddressSpace - words) {  // *a + words would overflow for huge *a
            sink.add(where, field,
                     "address: " + *address_text + " puts the last of " + std::to_string(words) +
                         " word(s) beyond register 65535");
        } else {
            f.address = static_cast<int>(*a);
        }
    }

    if (const auto text = scalar(entry, "order", file, field, sink)) {
        if (const auto o = parse_word_order(*text)) {
            f.order = *o;
        } else {
            sink.add(location(file, entry["order"].Mark()), field,
                     "unknown order '" + *text + "' (expected big or little)");
        }
    }

    if (const auto text = scalar(entry, "scale", file, field, sink)) {
        double s = 0.0;
        const auto where = location(file, entry["scale"].Mark());
        if (!YAML::convert<double>::decode(entry["scale"], s)) {
            sink.add(where, field, "scale: expected a number, got '" + *text + "'");
        } else if (!std::isfinite(s) || s == 0.0) {
            sink.add(where, field, "scale: must be finite and non-zero, got " + *text);
        } else {
            f.scale = s;
        }
    }

    if (const auto text = scalar(entry, "access", file, field, sink)) {
        if (*text == "ro" || *text == "rw") {
            f.writable = *text == "rw";
        } else {
            sink.add(location(file, entry["access"].Mark()), field,
                     "unknown access '" + *text + "' (expected ro or rw)");
        }
    }

    if (const auto text = scalar(entry, "unit", file, field, sink)) {
        f.unit = *text;
    }
    if (const auto text = scalar(entry, "description", file, field, sink)) {
        f.description = *text;
    }

    // A broken entry is not kept: checking it for duplicates or overlaps would only repeat
    // the first problem in other words.
    if (sink.size() != errors_before) {
        return;
    }
    for (const auto& other : map.fields) {
        if (other.name == f.name) {
            sink.add(
                f.where, field,
                "duplicate name: '" + f.name + "' is already defined at " + other.where.describe());
            return;
        }
    }
    for (const auto& other : map.fields) {
        if (f.address < other.end_address() && other.address < f.end_address()) {
            sink.add(f.where, field,
                     "'" + f.name + "' (" + words_text(f) + ") overlaps '" + other.name + "' (" +
                         words_text(other) + ", defined at " + other.where.describe() + ")");
            return;
        }
    }
    map.fields.push_back(std::move(f));
}

}  // namespace

RegisterMap parse_register_map(std::string_view yaml_text, const std::string& source_name) {
    const std::string& file = source_name;
    const YAML::Node root = detail::parse_yaml(yaml_text, file);
    if (!root.IsMap()) {
        throw InputError(Diagnostic{location(file, root.Mark()), "",
                                    "a register map is a YAML mapping with name: and registers:"});
    }

    RegisterMap map;
    detail::SortedSink sink;
    for (const auto& kv : root) {
        const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string{};
        if (key != "name" && key != "registers" && key != "description") {
            sink.add(location(file, kv.first.Mark()), key,
                     "unknown key '" + key + "' (expected name, registers, description)");
        }
    }

    if (const YAML::Node n = root["name"]; !n.IsDefined()) {
        sink.add(location(file, root.Mark()), "name", "missing 'name'");
    } else if (!n.IsScalar() || n.Scalar().empty()) {
        sink.add(location(file, n.Mark()), "name", "expected a non-empty string");
    } else {
        map.name = n.Scalar();
    }

    if (const YAML::Node regs = root["registers"]; !regs.IsDefined()) {
        sink.add(location(file, root.Mark()), "registers", "missing 'registers'");
    } else if (!regs.IsSequence()) {
        sink.add(location(file, regs.Mark()), "registers",
                 "expected a sequence of register entries");
    } else {
        std::size_t index = 0;
        for (const auto& entry : regs) {
            parse_entry(entry, index++, file, sink, map);
        }
    }
    sink.throw_if_any();
    return map;
}

RegisterMap load_register_map(const std::filesystem::path& path) {
    return parse_register_map(detail::read_text(path), path.string());
}

// ---- the value codec ----

namespace {

// Assembles the words into one unsigned value, most significant word first.
std::uint64_t join_words(WordOrder order, std::span<const std::uint16_t> words) {
    std::uint64_t raw = 0;
    for (std::size_t i = 0; i < words.size(); ++i) {
        const std::size_t k = order == WordOrder::big ? i : words.size() - 1 - i;
        raw = (raw << 16U) | words[k];
    }
    return raw;
}

void split_words(WordOrder order, std::uint64_t raw, std::span<std::uint16_t> words) {
    for (std::size_t i = 0; i < words.size(); ++i) {
        // Word i counted from the least significant end.
        const auto w = static_cast<std::uint16_t>(raw >> (16U * i));
        const std::size_t k = order == WordOrder::big ? words.size() - 1 - i : i;
        words[k] = w;
    }
}

// Shortest text that reads back as the same double ("0.001", "1e+300"), unlike to_string's
// fixed six decimals.
std::string number(double v) {
    char buffer[32];
    const auto [end, ec] = std::to_chars(std::begin(buffer), std::end(buffer), v);
    return ec == std::errc{} ? std::string(buffer, end) : std::string{"?"};
}

Error encode_error(const RegisterField& f, double value, const std::string& why) {
    return make_error(Errc::protocol, f.name + ": cannot encode " + number(value) + " as " +
                                          std::string{to_string(f.type)} + ": " + why);
}

}  // namespace

Result<void> encode_field(const RegisterField& f, double value, std::span<std::uint16_t> words) {
    if (words.size() != word_count(f.type)) {
        return make_error(Errc::protocol, f.name + ": " + std::string{to_string(f.type)} +
                                              " needs " + std::to_string(word_count(f.type)) +
                                              " words, got " + std::to_string(words.size()));
    }
    const double raw = value / f.scale;
    if (!std::isfinite(raw)) {
        return encode_error(f, value, "not finite");
    }

    std::uint64_t bits = 0;
    const auto integer = [&](double lo, double hi) -> Result<void> {
        const double r = std::round(raw);
        if (r < lo || r > hi) {
            return encode_error(f, value,
                                "raw value " + number(r) + " out of range [" + number(lo) + ", " +
                                    number(hi) + "]");
        }
        // Two's complement bit pattern of the signed types, truncated to the type's width by
        // split_words.
        bits = static_cast<std::uint64_t>(static_cast<std::int64_t>(r));
        return {};
    };
    Result<void> fits;
    switch (f.type) {
        case RegisterType::int16:
            fits = integer(-32768.0, 32767.0);
            break;
        case RegisterType::uint16:
            fits = integer(0.0, 65535.0);
            break;
        case RegisterType::int32:
            fits = integer(-2147483648.0, 2147483647.0);
            break;
        case RegisterType::uint32:
            fits = integer(0.0, 4294967295.0);
            break;
        case RegisterType::float32: {
            constexpr auto kMax = static_cast<double>(std::numeric_limits<float>::max());
            if (std::fabs(raw) > kMax) {
                fits = encode_error(f, value, "raw value beyond the float32 range");
            } else {
                bits = std::bit_cast<std::uint32_t>(static_cast<float>(raw));
            }
            break;
        }
        case RegisterType::float64:
            bits = std::bit_cast<std::uint64_t>(raw);
            break;
    }
    if (!fits) {
        return fits;
    }
    split_words(f.order, bits, words);
    return {};
}

double decode_field(const RegisterField& f, std::span<const std::uint16_t> words) {
    if (words.size() != word_count(f.type)) {
        throw std::invalid_argument(f.name + ": " + std::string{to_string(f.type)} + " needs " +
                                    std::to_string(word_count(f.type)) + " words, got " +
                                    std::to_string(words.size()));
    }
    const std::uint64_t bits = join_words(f.order, words);
    double raw = 0.0;
    switch (f.type) {
        case RegisterType::int16:
            raw = static_cast<std::int16_t>(static_cast<std::uint16_t>(bits));
            break;
        case RegisterType::uint16:
            raw = static_cast<std::uint16_t>(bits);
            break;
        case RegisterType::int32:
            raw = static_cast<std::int32_t>(static_cast<std::uint32_t>(bits));
            break;
        case RegisterType::uint32:
            raw = static_cast<std::uint32_t>(bits);
            break;
        case RegisterType::float32:
            raw = static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(bits)));
            break;
        case RegisterType::float64:
            raw = std::bit_cast<double>(bits);
            break;
    }
    return raw * f.scale;
}

}  // namespace gyrocal::protocol
