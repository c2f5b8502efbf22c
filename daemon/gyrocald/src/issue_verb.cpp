// The issue verb (docs/control-api.md "Control API", `issue`; ISO/IEC 17025 7.8.8): checked on the
// loop against the journal and the laboratory (plan_issue), drawn on the compile worker
// (render_issued), stored on the loop. One at a time: each takes the next number.

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>

#include "gyrocal/control/reply.hpp"
#include "gyrocal/daemon/server.hpp"
#include "gyrocal/report/dcc_signature.hpp"
#include "gyrocal/session/outputs.hpp"
#include "issue.hpp"

namespace gyrocal::daemon {

namespace asio = boost::asio;
using control::ErrorCode;
using control::Json;

namespace {

// Issue 30 item 3: only an issued DCC is signed (a draft says draft), with the laboratory's key
// when it is there; a signature that cannot be made is no reason to refuse the issue (the PDF
// and the journal's signed record stand), so it is logged and the DCC is issued unsigned.
void sign_dcc_with(std::string& xml, const std::filesystem::path& key) {
    std::error_code ec;
    if (!std::filesystem::exists(key, ec)) {
        spdlog::warn(
            "issue: no DCC key at {} (gyrocal key create --dcc --out {}): the DCC is "
            "issued unsigned",
            key.string(), key.string());
        return;
    }
    auto signed_xml = report::sign_dcc(xml, key, key.string() + ".crt");
    if (!signed_xml) {
        spdlog::error("issue: the DCC could not be signed, issued unsigned: {}",
                      signed_xml.error().message);
        return;
    }
    xml = std::move(signed_xml).value();
}

}  // namespace

std::optional<std::string> Server::issue(const Json& id, const control::IssueRequest& r,
                                         ReplyFn done) {
    if (issuing_) {
        return control::encode_error(id, ErrorCode::busy,
                                     "a certificate is being issued; each takes the next number, "
                                     "so issue again in a moment");
    }
    auto planned = plan_issue(journal_, r, config_.laboratory, session::utc_date());
    if (auto* refusal = std::get_if<IssueRefusal>(&planned)) {
        return control::encode_error(id, refusal->code, refusal->message);
    }
    if (r.dry_run) {
        // What the console shows before the signatory confirms (issue 25). Issues are one at a
        // time and each takes the next serial, so the number holds unless another issue lands
        // first; the real reply names the number taken.
        const auto& c = std::get<IssueJob>(planned).issued;
        return control::encode_ok(id, {{"session", c.session_id},
                                       {"number", c.number},
                                       {"serial", c.serial},
                                       {"signatory", c.signatory},
                                       {"replaces", c.replaces},
                                       {"correction", c.correction},
                                       {"dry_run", true}});
    }
    auto job = std::make_shared<IssueJob>(std::get<IssueJob>(std::move(planned)));
    issuing_ = true;
    asio::post(compile_pool_, [this, done = std::move(done), id, job] {
        auto drawn = std::make_shared<Result<session::Outputs>>(
            make_error(Errc::invalid_state, "the certificate was not drawn"));
        try {
            *drawn = render_issued(*job);
        } catch (const std::exception& e) {
            *drawn = make_error(Errc::invalid_state, std::string{"issue failed: "} + e.what());
        }
        if (*drawn) {
            sign_dcc_with(drawn->value().certificate_xml, config_.dcc_key);
        }
        asio::post(io_, [this, done, id, job, drawn] {
            std::string reply;
            if (!*drawn) {
                reply =
                    control::encode_error(id, ErrorCode::invalid_state, drawn->error().describe());
            } else {
                journal::IssuedCertificate cert = job->issued;
                cert.pdf = drawn->value().certificate_pdf;
                cert.xml = drawn->value().certificate_xml;
                auto stored = journal_.store_issued(cert);
                if (!stored) {
                    reply = control::encode_error(id, ErrorCode::invalid_state,
                                                  stored.error().describe());
                } else {
                    const auto& s = stored.value();
                    spdlog::info(
                        "session {}: certificate {} issued by {}{}", s.session_id, s.number,
                        s.signatory,
                        s.replaces.empty() ? "" : " (" + s.correction + " of " + s.replaces + ")");
                    reply = control::encode_ok(id, {{"session", s.session_id},
                                                    {"number", s.number},
                                                    {"serial", s.serial},
                                                    {"signatory", s.signatory},
                                                    {"issued_at", s.issued_at},
                                                    {"replaces", s.replaces},
                                                    {"correction", s.correction}});
                }
            }
            issuing_ = false;
            done(std::move(reply));
        });
    });
    return std::nullopt;
}

}  // namespace gyrocal::daemon
