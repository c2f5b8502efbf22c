#pragma once
// Modbus holding-register maps, loaded from YAML, and the codec between an engineering value
// and the 16-bit registers that carry it. Shared by the simulated turntable (which serves the
// map) and the Modbus turntable driver (which reads it), so both sides agree on every address,
// type, word order and scale by construction. Pure: no I/O beyond reading the map file.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/protocol/modbus_crc.hpp"
#include "gyrocal/api/result.hpp"

namespace gyrocal::protocol {

enum class RegisterType { int16, uint16, int32, uint32, float32, float64 };

// Order of the 16-bit words of a multi-register value. big: the most significant word at the
// lowest address ("ABCD"); little: the least significant word first ("CDAB"). Bytes within a
// word are always big-endian, as Modbus transmits them, so they are not a choice here.
enum class WordOrder { big, little };

// Registers a value of the type occupies: 1, 1, 2, 2, 2, 4.
std::size_t word_count(RegisterType t);

// The names used in the YAML file: "int16", …, "float64"; "big", "little".
std::string_view to_string(RegisterType t);
std::optional<RegisterType> parse_register_type(std::string_view text);
std::string_view to_string(WordOrder order);
std::optional<WordOrder> parse_word_order(std::string_view text);

struct RegisterField {
    std::string name;  // e.g. "position_deg"
    int address = 0;   // 0-based holding-register address
    RegisterType type = RegisterType::uint16;
    WordOrder order = WordOrder::big;
    double scale = 1.0;     // engineering value = raw × scale
    bool writable = false;  // access: ro | rw
    std::string unit, description;
    SourceLocation where;  // where it was defined (for later diagnostics)

    // One past the last register: address + word_count(type).
    int end_address() const;
};

class RegisterMap {
  public:
    std::string name;                   // map name from the file
    std::vector<RegisterField> fields;  // in file order

    // nullptr when absent.
    const RegisterField* find(std::string_view field_name) const;
    // Throws std::out_of_range naming the map and the field.
    const RegisterField& at(std::string_view field_name) const;
    // [lowest_address(), end_address()) spans every field's words; both 0 for an empty map.
    int lowest_address() const;
    int end_address() const;
};

// Loads a map such as
//
//   name: gyrocal-sim turntable
//   registers:
//     - { name: status, address: 0, type: uint16, access: ro, description: "bit 0 ready" }
//     - { name: position_deg, address: 2, type: float64, order: big, scale: 1.0, unit: deg }
//
// Top-level keys: name (required), registers (required, a sequence), description (optional).
// Entry keys: name, address, type (required); order (big), scale (1.0), access (ro), unit,
// description (optional). address is a decimal or 0x-hex integer whose last word is at most
// 65535. Throws InputError carrying every problem at file:line:column and naming the field:
// unreadable file, YAML syntax, missing or unknown keys, unknown type/order/access, bad address,
// scale 0 or not finite, duplicate names, overlapping fields (naming both).
RegisterMap load_register_map(const std::filesystem::path& path);
RegisterMap parse_register_map(std::string_view yaml_text, const std::string& source_name);

// Encodes an engineering value into word_count(f.type) words: raw = value / scale, rounded to
// nearest (halves away from zero) for the integer types, rounded to nearest float for float32.
// Errc::protocol when the value or raw value is not finite, the raw value does not fit the
// type, or words.size() != word_count(f.type); `words` is then left untouched.
Result<void> encode_field(const RegisterField& f, double value, std::span<std::uint16_t> words);

// Decodes exactly word_count(f.type) words to raw × scale. A wrong number of words is a
// programming error: std::invalid_argument.
double decode_field(const RegisterField& f, std::span<const std::uint16_t> words);

}  // namespace gyrocal::protocol
