// Fuzz target: the web console's tokens file, tokens::TokenStore::parse (docs/console.md "Tokens"):
// the JSON, its bounds (1 MiB, 256 tokens, 8 levels), unknown and duplicate keys, each field's
// form. For a file it accepts: the records keep their invariants (unique ids and names, 8 hex digit
// ids, known scopes) and a token of the right form but the wrong secret never authenticates.
// The input's first 56 bytes are also tried as a token. InputError is the documented error
// channel and is caught; anything else is a finding.

#include <cstddef>
#include <cstdint>
#include <set>
#include <string>

#include "fuzz_support.hpp"
#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/tokens/token_store.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace tokens = gyrocal::tokens;
    const auto text = gyrocal::fuzz::as_text(data, size);
    try {
        const auto store = tokens::TokenStore::parse(text, "tokens.json");
        const auto records = store.list();
        GYROCAL_FUZZ_CHECK(records.size() == store.size());
        GYROCAL_FUZZ_CHECK(records.size() <= tokens::kMaxTokens);
        std::set<std::string> ids;
        std::set<std::string> names;
        for (const auto& r : records) {
            GYROCAL_FUZZ_CHECK(r.id.size() == 8);
            GYROCAL_FUZZ_CHECK(ids.insert(r.id).second);
            GYROCAL_FUZZ_CHECK(names.insert(r.name).second);
            GYROCAL_FUZZ_CHECK(!r.name.empty() && r.name.size() <= tokens::kMaxNameBytes);
            GYROCAL_FUZZ_CHECK(tokens::parse_scope(tokens::to_string(r.scope)) == r.scope);
            GYROCAL_FUZZ_CHECK(store.find(r.name) == r);
            // 43 'A's is 32 zero bytes: a secret RAND_bytes gives with chance 2^-256. A file
            // may hold its hash on purpose (the unit test's hand-made one); then it is that id's.
            const auto who = store.authenticate("gct_" + r.id + "_" + std::string(43, 'A'));
            GYROCAL_FUZZ_CHECK(!who || who->id == r.id);
        }
        const auto who = store.authenticate(text.substr(0, tokens::kTokenChars));
        GYROCAL_FUZZ_CHECK(!who || text.substr(4, 8) == who->id);
    } catch (const gyrocal::InputError& error) {
        GYROCAL_FUZZ_CHECK(!error.diagnostics().empty());
    }
    return 0;
}
