#include "gyrocal/tokens/token_store.hpp"

#include <openssl/crypto.h>
#include <openssl/rand.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>
#include <set>

#include "gyrocal/api/base64.hpp"
#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/file_io.hpp"
#include "gyrocal/api/hex.hpp"
#include "gyrocal/api/sha256.hpp"
#include "gyrocal/api/text.hpp"

namespace gyrocal::tokens {

namespace {

using Json = nlohmann::ordered_json;

constexpr std::string_view kPrefix = "gct_";
constexpr std::size_t kIdChars = 8;
constexpr std::size_t kSecretBytes = 32;
constexpr std::size_t kSecretChars = 43;  // base64url of 32 bytes, unpadded: ceil(256 / 6)
constexpr std::size_t kSaltBytes = 16;
constexpr std::size_t kHashBytes = 32;
constexpr int kFormatVersion = 1;

constexpr std::array<std::string_view, 5> kScopeNames{"view", "control", "admin", "issue",
                                                      "records"};

bool is_base64url(char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' ||
           c == '_';
}

// `text` as bytes when it is exactly 2 * bytes lowercase hex digits, the form the store writes.
std::optional<std::string> from_hex(std::string_view text, std::size_t bytes) {
    if (text.size() != 2 * bytes || !std::all_of(text.begin(), text.end(), is_lower_hex)) {
        return std::nullopt;
    }
    return gyrocal::from_hex(text);
}

std::optional<std::string> random_bytes(std::size_t n) {
    std::string out(n, '\0');
    if (RAND_bytes(reinterpret_cast<unsigned char*>(out.data()), static_cast<int>(n)) != 1) {
        return std::nullopt;
    }
    return out;
}

// SHA-256(salt || token) (docs/console.md "Tokens"), 32 bytes.
std::string token_hash(std::string_view salt, std::string_view token) {
    Sha256 h;
    h.update(salt);
    h.update(token);
    const auto digest = h.digest();
    return {reinterpret_cast<const char*>(digest.data()), digest.size()};
}

// RFC 4648 section 5: the URL-safe alphabet, without padding.
std::string base64url(std::string_view bytes) {
    std::string text = encode_base64(bytes);
    while (!text.empty() && text.back() == '=') {
        text.pop_back();
    }
    for (char& c : text) {
        c = c == '+' ? '-' : c == '/' ? '_' : c;
    }
    return text;
}

bool has_token_form(std::string_view token) {
    if (token.size() != kTokenChars || token.substr(0, kPrefix.size()) != kPrefix ||
        token[kPrefix.size() + kIdChars] != '_') {
        return false;
    }
    const auto id = token.substr(kPrefix.size(), kIdChars);
    const auto secret = token.substr(kPrefix.size() + kIdChars + 1);
    return secret.size() == kSecretChars && std::all_of(id.begin(), id.end(), is_lower_hex) &&
           std::all_of(secret.begin(), secret.end(), is_base64url);
}

std::string utc_now() {
    const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    std::tm tm{};
    ::gmtime_r(&now, &tm);
    std::array<char, 32> text{};
    const std::size_t n = std::strftime(text.data(), text.size(), "%Y-%m-%dT%H:%M:%SZ", &tm);
    return {text.data(), n};
}

// "2026-01-05T10:00:00Z": digits where utc_now() puts digits, its separators elsewhere.
bool is_utc_time(std::string_view text) {
    constexpr std::string_view kShape = "dddd-dd-ddTdd:dd:ddZ";
    if (text.size() != kShape.size()) {
        return false;
    }
    for (std::size_t i = 0; i < kShape.size(); ++i) {
        const bool digit = text[i] >= '0' && text[i] <= '9';
        if (kShape[i] == 'd' ? !digit : text[i] != kShape[i]) {
            return false;
        }
    }
    return true;
}

std::optional<std::string> name_problem(std::string_view text, std::size_t max_bytes) {
    if (text.empty()) {
        return std::string{"must not be empty"};
    }
    return gyrocal::text_problem(text, max_bytes);
}

// Refuses nesting past kMaxDepth and duplicate keys while nlohmann parses (it would keep the
// last of two keys silently), through its parser callback: each problem is thrown out of it.
struct ShapeProblem {
    std::string message;
};

Json parse_json(std::string_view text, const std::string& file) {
    std::vector<std::set<std::string>> open;  // the keys of each open object (arrays: none)
    const Json::parser_callback_t check = [&open](int /*depth*/, Json::parse_event_t event,
                                                  Json& parsed) {
        switch (event) {
            case Json::parse_event_t::object_start:
            case Json::parse_event_t::array_start:
                if (open.size() >= kMaxDepth) {
                    throw ShapeProblem{"nests deeper than the limit of " +
                                       std::to_string(kMaxDepth) + " levels"};
                }
                open.emplace_back();
                break;
            case Json::parse_event_t::object_end:
            case Json::parse_event_t::array_end:
                open.pop_back();
                break;
            case Json::parse_event_t::key:
                if (!open.back().insert(parsed.get<std::string>()).second) {
                    throw ShapeProblem{"duplicate key '" +
                                       gyrocal::printable(parsed.get<std::string>()) + "'"};
                }
                break;
            case Json::parse_event_t::value:
                break;
        }
        return true;
    };
    try {
        return Json::parse(text, check);
    } catch (const ShapeProblem& p) {
        throw InputError(Diagnostic{{file, 0, 0}, "", p.message});
    } catch (const Json::parse_error& e) {
        // Where it went wrong, as line and column from nlohmann's byte count (1-based).
        const std::size_t at = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
        const std::string_view head = text.substr(0, at);
        const auto line = 1 + std::count(head.begin(), head.end(), '\n');
        const std::size_t nl = head.rfind('\n');
        const std::size_t column = nl == std::string_view::npos ? at + 1 : at - nl;
        std::string what = e.what();
        if (const auto end = what.find("] ");
            !what.empty() && what.front() == '[' && end != std::string::npos) {
            what.erase(0, end + 2);
        }
        // nlohmann quotes what it last read ("; last read: '…'"): from this file, a salt or a
        // hash, which no log may hold (issue 30 item 7). The line and column say where.
        if (const auto quoted = what.find("; last read:"); quoted != std::string::npos) {
            what.erase(quoted);
        }
        throw InputError(Diagnostic{
            {file, static_cast<int>(line), static_cast<int>(column)}, "", "not JSON: " + what});
    } catch (const std::exception& e) {
        throw InputError(Diagnostic{{file, 0, 0}, "", std::string{"not JSON: "} + e.what()});
    }
}

}  // namespace

std::string_view to_string(Scope scope) {
    const auto index = static_cast<std::size_t>(scope);
    return index < kScopeNames.size() ? kScopeNames[index] : std::string_view{"unknown"};
}

std::optional<Scope> parse_scope(std::string_view text) {
    for (std::size_t i = 0; i < kScopeNames.size(); ++i) {
        if (kScopeNames[i] == text) {
            return static_cast<Scope>(i);
        }
    }
    return std::nullopt;
}

bool permits(Scope have, Scope need) {
    // Not a ladder since issue 25: `issue` is a signatory's (view and issue only), and issuing
    // is no longer admin's, so a certificate is signed only by a token a signatory holds.
    switch (need) {
        case Scope::view:
            return have != Scope::records;  // a records token reads the archive only
        case Scope::control:
            return have == Scope::control || have == Scope::admin;
        case Scope::admin:
            return have == Scope::admin;
        case Scope::issue:
            return have == Scope::issue;
        case Scope::records:
            return have == Scope::records;
    }
    return false;
}

TokenStore TokenStore::load(const std::filesystem::path& file) {
    std::error_code ec;
    const auto status = std::filesystem::symlink_status(file, ec);
    if (ec && ec != std::errc::no_such_file_or_directory) {
        throw InputError(Diagnostic{{file.string(), 0, 0}, "", "cannot read: " + ec.message()});
    }
    if (status.type() == std::filesystem::file_type::not_found) {
        return TokenStore{file};
    }
    // The hashes are the secret's stand-ins: a file others may read is refused, not trusted
    // (issue 30 item 7), with the command that fixes it.
    struct stat st {};
    if (status.type() == std::filesystem::file_type::regular && ::stat(file.c_str(), &st) == 0 &&
        (st.st_mode & 077U) != 0) {
        char mode[8];
        std::snprintf(mode, sizeof mode, "%04o", st.st_mode & 07777U);
        throw InputError(Diagnostic{{file.string(), 0, 0},
                                    "",
                                    std::string{"is readable or writable by others (mode "} + mode +
                                        "); run: chmod 600 " + file.string()});
    }
    return parse(read_text_file(file.string(), kMaxFileBytes, "the tokens file"), file);
}

TokenStore TokenStore::parse(std::string_view text, const std::filesystem::path& file) {
    const std::string name = file.string();
    if (text.size() > kMaxFileBytes) {
        refuse_file_size(text, name, text.size(), kMaxFileBytes, "the tokens file");
    }
    const Json root = parse_json(text, name);
    DiagnosticSink sink;
    const auto problem = [&](const std::string& field, const std::string& message) {
        sink.add({name, 0, 0}, field, message);
    };
    TokenStore store{file};
    if (!root.is_object()) {
        problem("", "the tokens file must be a JSON object {\"version\": 1, \"tokens\": [...]}");
        sink.throw_if_any();
    }
    for (const auto& [key, value] : root.items()) {
        if (key != "version" && key != "tokens") {
            problem(gyrocal::printable(key), "unknown key (accepted: version, tokens)");
        }
    }
    const auto version = root.find("version");
    if (version == root.end()) {
        problem("version", "is missing (expected 1)");
    } else if (!version->is_number_integer() || version->get<std::int64_t>() != kFormatVersion) {
        problem("version", "must be 1, got " + version->dump());
    }
    const auto tokens = root.find("tokens");
    if (tokens == root.end() || !tokens->is_array()) {
        problem("tokens",
                tokens == root.end() ? "is missing (expected an array)" : "must be an array");
        sink.throw_if_any();
    }
    if (tokens->size() > kMaxTokens) {
        problem("tokens", "holds " + std::to_string(tokens->size()) +
                              " tokens, more than the limit of " + std::to_string(kMaxTokens));
        sink.throw_if_any();
    }
    std::set<std::string> ids;
    std::set<std::string> names;
    for (std::size_t i = 0; i < tokens->size(); ++i) {
        const Json& t = (*tokens)[i];
        const std::string at = "tokens[" + std::to_string(i) + "]";
        if (!t.is_object()) {
            problem(at, "must be an object");
            continue;
        }
        for (const auto& [key, value] : t.items()) {
            if (key != "id" && key != "name" && key != "scope" && key != "operator" &&
                key != "created_at" && key != "salt" && key != "sha256") {
                problem(at + "." + gyrocal::printable(key),
                        "unknown key (accepted: id, name, scope, operator, created_at, salt, "
                        "sha256)");
            }
        }
        // The field's string, or nothing after recording why there is none.
        const auto text_of = [&](const char* key) -> std::optional<std::string> {
            const auto it = t.find(key);
            if (it == t.end()) {
                problem(at + "." + key, "is missing");
                return std::nullopt;
            }
            if (!it->is_string()) {
                problem(at + "." + key, "must be a string");
                return std::nullopt;
            }
            return it->get<std::string>();
        };
        Entry e;
        bool good = true;
        const auto check = [&](const char* key, bool ok, const std::string& message) {
            if (!ok) {
                problem(at + "." + key, message);
                good = false;
            }
        };
        if (const auto v = text_of("id")) {
            check("id", v->size() == kIdChars && std::all_of(v->begin(), v->end(), is_lower_hex),
                  "must be 8 lowercase hex digits");
            check("id", ids.insert(*v).second, "another token has id " + gyrocal::printable(*v));
            e.record.id = *v;
        } else {
            good = false;
        }
        if (const auto v = text_of("name")) {
            const auto why = name_problem(*v, kMaxNameBytes);
            check("name", !why, why.value_or(""));
            check("name", names.insert(*v).second,
                  "another token is named '" + gyrocal::printable(*v) + "'");
            e.record.name = *v;
        } else {
            good = false;
        }
        if (const auto v = text_of("scope")) {
            const auto scope = parse_scope(*v);
            check("scope", scope.has_value(), "must be view, control, admin or issue");
            e.record.scope = scope.value_or(Scope::view);
        } else {
            good = false;
        }
        if (const auto v = text_of("operator")) {
            const auto why = name_problem(*v, kMaxOperatorBytes);
            check("operator", !why, why.value_or(""));
            e.record.operator_name = *v;
        } else {
            good = false;
        }
        if (const auto v = text_of("created_at")) {
            check("created_at", is_utc_time(*v), "must be a UTC time YYYY-MM-DDTHH:MM:SSZ");
            e.record.created_at = *v;
        } else {
            good = false;
        }
        if (const auto v = text_of("salt")) {
            auto salt = from_hex(*v, kSaltBytes);
            check("salt", salt.has_value(), "must be 32 lowercase hex digits (16 bytes)");
            e.salt = salt.value_or("");
        } else {
            good = false;
        }
        if (const auto v = text_of("sha256")) {
            auto hash = from_hex(*v, kHashBytes);
            check("sha256", hash.has_value(), "must be 64 lowercase hex digits (32 bytes)");
            e.sha256 = hash.value_or("");
        } else {
            good = false;
        }
        if (good) {
            store.entries_.push_back(std::move(e));
        }
    }
    sink.throw_if_any();
    return store;
}

Result<void> TokenStore::save(const std::vector<Entry>& entries) const {
    Json tokens = Json::array();
    for (const Entry& e : entries) {
        tokens.push_back(Json{{"id", e.record.id},
                              {"name", e.record.name},
                              {"scope", std::string{to_string(e.record.scope)}},
                              {"operator", e.record.operator_name},
                              {"created_at", e.record.created_at},
                              {"salt", to_hex(e.salt)},
                              {"sha256", to_hex(e.sha256)}});
    }
    const Json root{{"version", kFormatVersion}, {"tokens", std::move(tokens)}};
    return write_file_atomically(
        file_, root.dump(2) + "\n",
        std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
}

Result<std::pair<TokenRecord, std::string>> TokenStore::create(std::string name, Scope scope,
                                                               std::string operator_name) {
    if (operator_name.empty()) {
        operator_name = name;
    }
    if (const auto why = name_problem(name, kMaxNameBytes)) {
        return make_error(Errc::invalid_argument, "token name " + *why);
    }
    if (const auto why = name_problem(operator_name, kMaxOperatorBytes)) {
        return make_error(Errc::invalid_argument, "operator " + *why);
    }
    if (find(name)) {
        return make_error(Errc::invalid_state, "a token named '" + gyrocal::printable(name) +
                                                   "' exists (revoke it first)");
    }
    if (entries_.size() >= kMaxTokens) {
        return make_error(Errc::invalid_state, "there are " + std::to_string(kMaxTokens) +
                                                   " tokens already, the limit (revoke one)");
    }
    // A fresh id: 2^32 of them for at most 256 tokens, so a second draw is rare and a sixteenth
    // means the generator is broken.
    std::string id;
    for (int attempt = 0; attempt < 16 && id.empty(); ++attempt) {
        const auto bytes = random_bytes(kIdChars / 2);
        if (!bytes) {
            break;
        }
        id = to_hex(*bytes);
        if (std::any_of(entries_.begin(), entries_.end(),
                        [&id](const Entry& e) { return e.record.id == id; })) {
            id.clear();
        }
    }
    const auto secret = random_bytes(kSecretBytes);
    auto salt = random_bytes(kSaltBytes);
    if (id.empty() || !secret || !salt) {
        return make_error(Errc::fault, "no random bytes from RAND_bytes for a token");
    }
    std::string token = std::string{kPrefix} + id + "_" + base64url(*secret);
    Entry e{TokenRecord{id, std::move(name), scope, std::move(operator_name), utc_now()},
            std::move(*salt),
            {}};
    e.sha256 = token_hash(e.salt, token);
    std::vector<Entry> next = entries_;
    next.push_back(e);
    if (auto written = save(next); !written) {
        return written.error();
    }
    entries_ = std::move(next);
    return std::pair{std::move(e.record), std::move(token)};
}

Result<void> TokenStore::revoke(const std::string& name) {
    std::vector<Entry> next = entries_;
    const auto it = std::find_if(next.begin(), next.end(),
                                 [&name](const Entry& e) { return e.record.name == name; });
    if (it == next.end()) {
        return make_error(Errc::invalid_argument,
                          "no token named '" + gyrocal::printable(name) + "'");
    }
    next.erase(it);
    if (auto written = save(next); !written) {
        return written.error();
    }
    entries_ = std::move(next);
    return {};
}

std::vector<TokenRecord> TokenStore::list() const {
    std::vector<TokenRecord> out;
    out.reserve(entries_.size());
    for (const Entry& e : entries_) {
        out.push_back(e.record);
    }
    return out;
}

std::optional<TokenRecord> TokenStore::find(std::string_view name) const {
    for (const Entry& e : entries_) {
        if (e.record.name == name) {
            return e.record;
        }
    }
    return std::nullopt;
}

std::optional<TokenRecord> TokenStore::authenticate(std::string_view token) const {
    if (!has_token_form(token)) {
        return std::nullopt;
    }
    // The id is no secret (token_list shows it): it picks the entry, the hash decides.
    const auto id = token.substr(kPrefix.size(), kIdChars);
    for (const Entry& e : entries_) {
        if (e.record.id == id) {
            const std::string hash = token_hash(e.salt, token);
            if (e.sha256.size() == hash.size() &&
                CRYPTO_memcmp(hash.data(), e.sha256.data(), hash.size()) == 0) {
                return e.record;
            }
            return std::nullopt;
        }
    }
    return std::nullopt;
}

}  // namespace gyrocal::tokens
