// The token store (docs/console.md "Tokens"): a token authenticates, nothing else does, and the
// file holds only salted hashes, mode 0600.

#include "gyrocal/tokens/token_store.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

#include "gyrocal/api/diagnostic.hpp"
#include "temp_file.hpp"

namespace gyrocal::tokens {
namespace {

using test::TempDir;
using ::testing::HasSubstr;

std::string read_all(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

std::pair<TokenRecord, std::string> made(TokenStore& store, const std::string& name,
                                         Scope scope = Scope::view, std::string op = "") {
    auto r = store.create(name, scope, std::move(op));
    if (!r) {
        ADD_FAILURE() << r.error().describe();
        return {};
    }
    return std::move(r).value();
}

// SHA-256 by the openssl command, not by the code under test: `openssl dgst -sha256 -r FILE`.
std::string openssl_sha256(const std::filesystem::path& file) {
    const std::string command = "openssl dgst -sha256 -r '" + file.string() + "'";
    FILE* pipe = ::popen(command.c_str(), "r");
    if (pipe == nullptr) {
        return {};
    }
    std::array<char, 128> line{};
    std::string out;
    if (std::fgets(line.data(), static_cast<int>(line.size()), pipe) != nullptr) {
        out = line.data();
    }
    ::pclose(pipe);
    return out.substr(0, 64);
}

std::string unhex(const std::string& hex) {
    std::string out;
    for (std::size_t i = 0; i + 1 < hex.size(); i += 2) {
        out += static_cast<char>(std::stoi(hex.substr(i, 2), nullptr, 16));
    }
    return out;
}

TEST(Scope, NamesAndOrder) {
    EXPECT_EQ(to_string(Scope::control), "control");
    EXPECT_EQ(parse_scope("admin"), Scope::admin);
    EXPECT_EQ(parse_scope("Admin"), std::nullopt);
    // The table of docs/console.md "Tokens": each scope includes the ones above it.
    EXPECT_TRUE(permits(Scope::view, Scope::view));
    EXPECT_FALSE(permits(Scope::view, Scope::control));
    EXPECT_TRUE(permits(Scope::control, Scope::view));
    EXPECT_FALSE(permits(Scope::control, Scope::admin));
    EXPECT_TRUE(permits(Scope::admin, Scope::control));
    // Issue 25: issuing is the signatory's `issue` token's alone, and that token reads but
    // neither controls nor administers.
    EXPECT_EQ(parse_scope("issue"), Scope::issue);
    EXPECT_EQ(to_string(Scope::issue), "issue");
    EXPECT_TRUE(permits(Scope::issue, Scope::issue));
    EXPECT_TRUE(permits(Scope::issue, Scope::view));
    EXPECT_FALSE(permits(Scope::issue, Scope::control));
    EXPECT_FALSE(permits(Scope::admin, Scope::issue));
    EXPECT_FALSE(permits(Scope::control, Scope::issue));
    EXPECT_FALSE(permits(Scope::view, Scope::issue));
    // Issue 26 item 3: a records token reads the laboratory's records page and nothing of a
    // daemon's, and no daemon token reads the records.
    EXPECT_EQ(parse_scope("records"), Scope::records);
    EXPECT_EQ(to_string(Scope::records), "records");
    EXPECT_TRUE(permits(Scope::records, Scope::records));
    for (const Scope need : {Scope::view, Scope::control, Scope::admin, Scope::issue}) {
        EXPECT_FALSE(permits(Scope::records, need)) << to_string(need);
    }
    for (const Scope have : {Scope::view, Scope::control, Scope::admin, Scope::issue}) {
        EXPECT_FALSE(permits(have, Scope::records)) << to_string(have);
    }
}

TEST(TokenStore, AbsentFileIsEmpty) {
    TempDir dir;
    const auto store = TokenStore::load(dir.path() / "tokens.json");
    EXPECT_EQ(store.size(), 0U);
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "tokens.json"));
}

TEST(TokenStore, CreatedTokenAuthenticatesAndHasTheDocumentedForm) {
    TempDir dir;
    auto store = TokenStore::load(dir.path() / "tokens.json");
    const auto [record, token] = made(store, "wall display", Scope::control, "Li Wei");
    // gct_ + 8 hex (the id) + _ + 43 base64url (32 bytes: 256 bits / 6 rounded up).
    EXPECT_TRUE(std::regex_match(token, std::regex{"gct_[0-9a-f]{8}_[A-Za-z0-9_-]{43}"})) << token;
    EXPECT_EQ(token.substr(4, 8), record.id);
    EXPECT_EQ(record.name, "wall display");
    EXPECT_EQ(record.operator_name, "Li Wei");
    EXPECT_TRUE(std::regex_match(record.created_at,
                                 std::regex{"\\d{4}-\\d{2}-\\d{2}T\\d{2}:\\d{2}:\\d{2}Z"}));
    const auto who = store.authenticate(token);
    ASSERT_TRUE(who);
    EXPECT_EQ(*who, record);
    EXPECT_EQ(who->scope, Scope::control);
    ASSERT_EQ(store.list().size(), 1U);
    EXPECT_EQ(store.list()[0], record);
}

TEST(TokenStore, OperatorDefaultsToTheName) {
    TempDir dir;
    auto store = TokenStore::load(dir.path() / "tokens.json");
    EXPECT_EQ(made(store, "phone").first.operator_name, "phone");
}

TEST(TokenStore, WrongTruncatedAndMalformedTokensAreRefused) {
    TempDir dir;
    auto store = TokenStore::load(dir.path() / "tokens.json");
    const auto [record, token] = made(store, "a");
    std::string wrong = token;
    wrong.back() = wrong.back() == 'A' ? 'B' : 'A';  // same id, another secret
    EXPECT_FALSE(store.authenticate(wrong));
    EXPECT_FALSE(store.authenticate(token.substr(0, token.size() - 1)));
    EXPECT_FALSE(store.authenticate(token + "A"));
    EXPECT_FALSE(store.authenticate(""));
    EXPECT_FALSE(store.authenticate("Bearer " + token));
    std::string other_id = token;
    other_id[4] = other_id[4] == '0' ? '1' : '0';
    EXPECT_FALSE(store.authenticate(other_id));
    std::string bad_char = token;
    bad_char[20] = '+';  // standard base64, not base64url
    EXPECT_FALSE(store.authenticate(bad_char));
    EXPECT_FALSE(store.authenticate(std::string(56, '\0')));
}

TEST(TokenStore, RevokedTokenNoLongerAuthenticates) {
    TempDir dir;
    const auto file = dir.path() / "tokens.json";
    auto store = TokenStore::load(file);
    const auto [a, token_a] = made(store, "a");
    const auto [b, token_b] = made(store, "b", Scope::admin);
    ASSERT_TRUE(store.revoke("a").ok());
    EXPECT_FALSE(store.authenticate(token_a));
    EXPECT_TRUE(store.authenticate(token_b));
    EXPECT_FALSE(TokenStore::load(file).authenticate(token_a));
    const auto again = store.revoke("a");
    ASSERT_FALSE(again.ok());
    EXPECT_EQ(again.error().code, Errc::invalid_argument);
    ASSERT_EQ(store.list().size(), 1U);
    EXPECT_EQ(store.list()[0].name, "b");
}

TEST(TokenStore, ASecondStoreLoadingTheFileAuthenticatesTheSameToken) {
    TempDir dir;
    const auto file = dir.path() / "tokens.json";
    auto store = TokenStore::load(file);
    const auto [record, token] = made(store, "office", Scope::admin, "Zhang San");
    const auto second = TokenStore::load(file);
    const auto who = second.authenticate(token);
    ASSERT_TRUE(who);
    EXPECT_EQ(*who, record);
}

TEST(TokenStore, FileHoldsNoPlaintextAndIsMode0600) {
    TempDir dir;
    const auto file = dir.path() / "tokens.json";
    auto store = TokenStore::load(file);
    const auto [record, token] = made(store, "a");
    const std::string bytes = read_all(file);
    EXPECT_EQ(bytes.find(token), std::string::npos);
    EXPECT_EQ(bytes.find(token.substr(13)), std::string::npos);  // the secret part alone
    EXPECT_NE(bytes.find(record.id), std::string::npos);
    struct stat st {};
    ASSERT_EQ(::stat(file.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0600U);
    EXPECT_FALSE(std::filesystem::exists(dir.path() / ".tokens.json.tmp"));
}

TEST(TokenStore, ModeIs0600EvenOverAWiderStaleTemporary) {
    TempDir dir;
    const auto tmp = dir.write(".tokens.json.tmp", "stale");
    ::chmod(tmp.c_str(), 0666);
    auto store = TokenStore::load(dir.path() / "tokens.json");
    made(store, "a");
    struct stat st {};
    ASSERT_EQ(::stat((dir.path() / "tokens.json").c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0600U);
}

TEST(TokenStore, StoredHashIsSha256OfSaltThenToken) {
    TempDir dir;
    const auto file = dir.path() / "tokens.json";
    auto store = TokenStore::load(file);
    const auto [record, token] = made(store, "a");
    const std::string bytes = read_all(file);
    const std::smatch m = [&] {
        std::smatch found;
        std::regex_search(
            bytes, found,
            std::regex{"\"salt\": \"([0-9a-f]{32})\",\\s*\"sha256\": \"([0-9a-f]{64})\""});
        return found;
    }();
    ASSERT_EQ(m.size(), 3U) << bytes;
    // salt bytes || token, hashed by openssl.
    const auto input = dir.write("input", unhex(m[1].str()) + token);
    EXPECT_EQ(openssl_sha256(input), m[2].str());
}

TEST(TokenStore, HandWrittenFileAuthenticatesItsToken) {
    // salt = 16 zero bytes, token gct_0000abcd_ + 43 'A'; the hash from
    //   (head -c 16 /dev/zero; printf %s "$token") | openssl dgst -sha256
    const std::string token = "gct_0000abcd_" + std::string(43, 'A');
    const std::string text = R"({"version": 1, "tokens": [{"id": "0000abcd", "name": "n",
        "scope": "admin", "operator": "o", "created_at": "2026-01-05T10:00:00Z",
        "salt": "00000000000000000000000000000000",
        "sha256": "0578f645ca0bfb5a5f2d48b9a7c4abbbe8bcfa935a97ed36fa41f9b511c9e6b3"}]})";
    const auto store = TokenStore::parse(text, "hand.json");
    const auto who = store.authenticate(token);
    ASSERT_TRUE(who);
    EXPECT_EQ(who->name, "n");
    EXPECT_EQ(who->scope, Scope::admin);
    EXPECT_EQ(who->operator_name, "o");
    EXPECT_FALSE(store.authenticate("gct_0000abcd_" + std::string(42, 'A') + "B"));
}

TEST(TokenStore, DuplicateNameIsRefused) {
    TempDir dir;
    auto store = TokenStore::load(dir.path() / "tokens.json");
    made(store, "a");
    const auto r = store.create("a", Scope::admin, "");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::invalid_state);
    EXPECT_EQ(store.size(), 1U);
}

TEST(TokenStore, BadNamesAreRefused) {
    TempDir dir;
    auto store = TokenStore::load(dir.path() / "tokens.json");
    for (const std::string& name :
         {std::string{}, std::string(65, 'x'), std::string{"a\nb"}, std::string{"\xff"}}) {
        const auto r = store.create(name, Scope::view, "op");
        ASSERT_FALSE(r.ok()) << name;
        EXPECT_EQ(r.error().code, Errc::invalid_argument);
    }
    EXPECT_TRUE(store.create(std::string(64, 'x'), Scope::view, "").ok());  // 64 bytes: the limit
    EXPECT_TRUE(store.create("王", Scope::view, "").ok());
}

// Issue 30.5: a token's operator with a noncharacter signed every session it started with a
// name the certificate could not carry; the door now applies the certificate's rule.
TEST(TokenStore, NoncharactersInANameOrAnOperatorAreRefused) {
    TempDir dir;
    auto store = TokenStore::load(dir.path() / "tokens.json");
    const auto by_name = store.create("wall\xef\xbf\xbe", Scope::view, "op");  // U+FFFE
    ASSERT_FALSE(by_name.ok());
    EXPECT_THAT(by_name.error().message, HasSubstr("U+FFFE"));
    const auto by_operator = store.create("wall", Scope::control, "Li\xef\xb7\x90");  // U+FDD0
    ASSERT_FALSE(by_operator.ok());
    EXPECT_EQ(by_operator.error().code, Errc::invalid_argument);
    EXPECT_THAT(by_operator.error().message, HasSubstr("U+FDD0"));
}

TEST(TokenStore, The257thTokenIsRefused) {
    TempDir dir;
    const auto file = dir.path() / "tokens.json";
    auto store = TokenStore::load(file);
    for (int i = 0; i < 256; ++i) {
        ASSERT_TRUE(store.create("t" + std::to_string(i), Scope::view, "").ok()) << i;
    }
    const auto r = store.create("t256", Scope::view, "");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::invalid_state);
    EXPECT_EQ(TokenStore::load(file).size(), 256U);
}

TEST(TokenStore, AFailedWriteChangesNothing) {
    TempDir dir;
    auto store = TokenStore::load(dir.path() / "missing-folder" / "tokens.json");
    const auto r = store.create("a", Scope::view, "");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::io);
    EXPECT_EQ(store.size(), 0U);
}

// The error of parsing `text`, which must be an InputError.
std::string error_of(const std::string& text) {
    try {
        (void)TokenStore::parse(text, "/etc/gyrocal/tokens.json");
    } catch (const InputError& e) {
        return e.summary();
    }
    return "(no error)";
}

TEST(TokenStoreFile, CorruptFileErrorsNameFileAndField) {
    const std::string good_entry =
        R"("id": "0000abcd", "name": "n", "scope": "view", "operator": "o",
           "created_at": "2026-01-05T10:00:00Z", "salt": "00000000000000000000000000000000",
           "sha256": "0578f645ca0bfb5a5f2d48b9a7c4abbbe8bcfa935a97ed36fa41f9b511c9e6b3")";
    const auto with = [&](const std::string& extra) {
        return R"({"version": 1, "tokens": [{)" + good_entry + extra + "}]}";
    };
    EXPECT_EQ(error_of(with("")), "(no error)");
    EXPECT_EQ(error_of(with(R"(, "colour": "red")")),
              "/etc/gyrocal/tokens.json: tokens[0].colour: unknown key (accepted: id, name, scope, "
              "operator, created_at, salt, sha256)");
    std::string short_salt = with("");
    short_salt.replace(short_salt.find("\"salt\": \"00") + 9, 2, "");
    EXPECT_EQ(error_of(short_salt),
              "/etc/gyrocal/tokens.json: tokens[0].salt: must be 32 "
              "lowercase hex digits (16 bytes)");
    std::string bad_scope = with("");
    bad_scope.replace(bad_scope.find("\"view\""), 6, "\"root\"");
    EXPECT_EQ(error_of(bad_scope),
              "/etc/gyrocal/tokens.json: tokens[0].scope: must be view, control, admin or issue");
    EXPECT_EQ(error_of(R"({"version": 2, "tokens": []})"),
              "/etc/gyrocal/tokens.json: version: must be 1, got 2");
    EXPECT_EQ(error_of(R"({"version": 1})"),
              "/etc/gyrocal/tokens.json: tokens: is missing (expected an array)");
    // Line 2, column 12: the '}' where a value should be ("tokens": then a space, 10 bytes in).
    EXPECT_EQ(error_of("{\"version\": 1,\n \"tokens\": }").substr(0, 32),
              "/etc/gyrocal/tokens.json:2:12: n");
    EXPECT_EQ(error_of(R"({"version": 1, "version": 1, "tokens": []})"),
              "/etc/gyrocal/tokens.json: duplicate key 'version'");
    EXPECT_EQ(error_of(std::string(20, '[') + std::string(20, ']')),
              "/etc/gyrocal/tokens.json: nests deeper than the limit of 8 levels");
    const std::string two =
        R"({"version": 1, "tokens": [{)" + good_entry + "}, {" + good_entry + "}]}";
    EXPECT_EQ(error_of(two),
              "/etc/gyrocal/tokens.json: tokens[1].id: another token has id 0000abcd; "
              "/etc/gyrocal/tokens.json: tokens[1].name: another token is named 'n'");
}

TEST(TokenStoreFile, LoadRefusesAnOversizedFileAndADirectory) {
    TempDir dir;
    const auto big = dir.write("tokens.json", std::string(kMaxFileBytes + 1, ' '));
    ::chmod(big.c_str(), 0600);  // as the store writes it: a wider mode is refused before the size
    try {
        (void)TokenStore::load(big);
        FAIL() << "loaded";
    } catch (const InputError& e) {
        EXPECT_NE(e.summary().find(big.string()), std::string::npos) << e.summary();
        EXPECT_NE(e.summary().find("1048576 bytes (1 MiB)"), std::string::npos) << e.summary();
    }
    EXPECT_THROW((void)TokenStore::load(dir.path()), InputError);
}

TEST(TokenStoreFile, MoreThan256TokensInAFileIsRefused) {
    std::string text = R"({"version": 1, "tokens": [)";
    for (int i = 0; i < 257; ++i) {
        text += (i == 0 ? "" : ",") + std::string{"{}"};
    }
    text += "]}";
    EXPECT_EQ(error_of(text),
              "/etc/gyrocal/tokens.json: tokens: holds 257 tokens, more than the "
              "limit of 256");
}

// Issue 30 item 7: the temporary is created, never opened: a symlink planted at its name is
// not followed, its target unchanged.
TEST(TokenStore, ASymlinkPlantedAtTheTemporaryIsNotFollowed) {
    TempDir dir;
    const auto victim = dir.write("victim", "precious\n");
    std::filesystem::create_symlink(victim, dir.path() / ".tokens.json.tmp");
    auto store = TokenStore::load(dir.path() / "tokens.json");
    made(store, "a");
    EXPECT_EQ(read_all(victim), "precious\n");
    EXPECT_TRUE(std::filesystem::is_regular_file(
        std::filesystem::symlink_status(dir.path() / "tokens.json")));
    EXPECT_NE(read_all(dir.path() / "tokens.json").find("\"name\": \"a\""), std::string::npos);
    EXPECT_FALSE(
        std::filesystem::exists(std::filesystem::symlink_status(dir.path() / ".tokens.json.tmp")));
}

// A tokens file others may read is refused at load (the daemon's start), naming the chmod.
TEST(TokenStore, AFileReadableByOthersIsRefusedWithTheFix) {
    TempDir dir;
    const auto file = dir.path() / "tokens.json";
    {
        auto store = TokenStore::load(file);
        made(store, "a");
    }
    ::chmod(file.c_str(), 0644);
    try {
        (void)TokenStore::load(file);
        FAIL() << "a 0644 tokens file was accepted";
    } catch (const InputError& e) {
        const std::string text = e.diagnostics().at(0).describe();
        EXPECT_NE(text.find("mode 0644"), std::string::npos) << text;
        EXPECT_NE(text.find("chmod 600 " + file.string()), std::string::npos) << text;
    }
    ::chmod(file.c_str(), 0600);
    EXPECT_EQ(TokenStore::load(file).size(), 1U);
}

// A parse error names the line and column, never what the file holds there.
TEST(TokenStore, AParseErrorQuotesNothingOfTheFile) {
    const std::string secret = "5f2d48b9a7c4abbbe8bcfa935a97ed36";
    try {
        (void)TokenStore::parse("{\"version\": 1, \"tokens\": [{\"salt\": " + secret + "}]}",
                                "t.json");
        FAIL() << "not JSON was accepted";
    } catch (const InputError& e) {
        const std::string text = e.diagnostics().at(0).describe();
        EXPECT_EQ(text.find(secret.substr(0, 8)), std::string::npos) << text;
        EXPECT_NE(text.find("t.json:1:"), std::string::npos) << text;
    }
}

}  // namespace
}  // namespace gyrocal::tokens
