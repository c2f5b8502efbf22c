#pragma once
// The socket verbs behind `gyrocal token` (docs/console.md "Tokens"): token_create, token_list and
// token_revoke on the daemon's token store. Called by Server::dispatch on the event loop.
// Apart from server.cpp so that the dispatch gains one line a verb.

#include <optional>
#include <string>

#include "gyrocal/control/request.hpp"
#include "gyrocal/station/laboratory.hpp"
#include "gyrocal/tokens/token_store.hpp"

namespace gyrocal::daemon {

// `peer` is the client as the log names it ("uid 1000 (pid 4242)"). The token itself is in the
// reply only, never in the log. A token of scope `issue` is made only for an operator the
// laboratory file `lab` lists as a signatory (issue 25; ISO/IEC 17025 7.8.2.1 o: who authorises
// the certificate), so the console's Issue is a signatory's alone.
std::string token_create(tokens::TokenStore& store, const control::Json& id,
                         const control::TokenCreateRequest& r, const std::string& peer,
                         const std::optional<station::Laboratory>& lab);
std::string token_list(const tokens::TokenStore& store, const control::Json& id);
std::string token_revoke(tokens::TokenStore& store, const control::Json& id,
                         const control::TokenRevokeRequest& r, const std::string& peer);

}  // namespace gyrocal::daemon
