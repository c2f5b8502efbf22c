// `gyrocal certificate SESSION --out FILE` and `gyrocal export SESSION --out DIR`: a session's
// files saved from the daemon, each written atomically.

#include <filesystem>
#include <ostream>

#include "atomic_file.hpp"
#include "client_commands.hpp"
#include "gyrocal/api/base64.hpp"
#include "gyrocal/cli/cli.hpp"

namespace gyrocal::cli {

using control::Json;

namespace {

// The certificate's bytes out of a certificate reply, or nothing after printing why.
std::optional<std::string> pdf_of(const Json& body, std::ostream& err) {
    const Json encoded = body.value("pdf_base64", Json{});
    if (!encoded.is_string()) {
        err << "gyrocal: the certificate reply has no pdf_base64 string\n";
        return std::nullopt;
    }
    auto pdf = decode_base64(encoded.get<std::string>());
    if (!pdf) {
        err << "gyrocal: the certificate reply's pdf_base64 is not valid: " << pdf.error().message
            << "\n";
        return std::nullopt;
    }
    return std::move(pdf).value();
}

// The DCC's text out of a certificate reply with format xml, or nothing after printing why.
std::optional<std::string> xml_of(const Json& body, std::ostream& err) {
    const Json xml = body.value("xml", Json{});
    if (!xml.is_string() || xml.get<std::string>().empty()) {
        err << "gyrocal: the certificate reply has no xml text\n";
        return std::nullopt;
    }
    return xml.get<std::string>();
}

// "draft" or "certificate GC-2026-0001".
std::string status_of(const Json& body) {
    if (body.value("issued", false)) {
        return "certificate " + body.value("number", std::string{"?"});
    }
    return "draft (not issued)";
}

}  // namespace

int certificate_command(const ExportArgs& a, const ClientOptions& options, std::ostream& out,
                        std::ostream& err) {
    int code = kExitOk;
    const bool xml = a.xml;
    Json body;
    if (code = call(options, control::CertificateRequest{a.session, xml}, body, err);
        code != kExitOk) {
        return code;
    }
    const auto bytes = xml ? xml_of(body, err) : pdf_of(body, err);
    if (!bytes) {
        return kExitFailure;
    }
    const std::filesystem::path file = a.out;
    if (!write_atomically(file, *bytes, err)) {
        return kExitFailure;
    }
    out << "wrote " << file.string() << " (" << bytes->size() << " bytes, " << status_of(body)
        << ")\n";
    return kExitOk;
}

int export_command(const ExportArgs& a, const ClientOptions& options, std::ostream& out,
                   std::ostream& err) {
    int code = kExitOk;
    auto connection = connect(options, err);
    if (!connection) {
        return kExitUnreachable;
    }
    // The state decides what there is to save: a session that has not finished has readings
    // but neither results nor a certificate.
    Json shown;
    if (code = exchange(*connection, control::ShowRequest{a.session}, shown, err);
        code != kExitOk) {
        return code;
    }
    const std::string state =
        text_of(shown.value("session", Json::object()).value("state", Json{}));
    Json results;
    if (code = exchange(*connection, control::ResultsRequest{a.session}, results, err);
        code != kExitOk) {
        return code;
    }

    const std::filesystem::path dir = a.out;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) {
        err << "error: " << dir.string() << ": " << ec.message() << "\n";
        return kExitFailure;
    }
    const Json raw_csv = results.value("raw_csv", Json{});
    if (!raw_csv.is_string()) {
        err << "gyrocal: the results reply has no raw_csv text\n";
        return kExitFailure;
    }
    if (!write_atomically(dir / "raw.csv", raw_csv.get<std::string>(), err)) {
        return kExitFailure;
    }
    // A static record's samples (issue 27 item 1) are raw data too: written whatever the state.
    std::filesystem::remove(dir / "static.csv", ec);
    if (results.value("static_rows", std::uint64_t{0}) > 0) {
        // Asked for page by page (control::kStaticRowsPerReply rows a reply), so a long record
        // never makes one reply larger than a client's queue.
        std::string csv;
        std::uint64_t from = 0;
        for (;;) {
            control::ResultsRequest page{a.session};
            page.static_from = from;
            Json part;
            if (code = exchange(*connection, page, part, err); code != kExitOk) {
                return code;
            }
            const Json text = part.value("static_csv", Json{});
            if (!text.is_string()) {
                err << "gyrocal: the results reply has no static_csv page from row " << from
                    << "\n";
                return kExitFailure;
            }
            csv += text.get<std::string>();
            const Json next = part.value("static_next", Json{});
            if (!next.is_number_unsigned() || next.get<std::uint64_t>() <= from) {
                break;
            }
            from = next.get<std::uint64_t>();
        }
        if (!write_atomically(dir / "static.csv", csv, err)) {
            return kExitFailure;
        }
        out << "wrote " << (dir / "static.csv").string() << " (the static record's longest of "
            << results.value("static_segments", 1) << " segment(s))\n";
    }
    if (state != "finished") {
        err << "gyrocal: session " << a.session << " is " << (is_final_state(state) ? "" : "still ")
            << state << ", not finished: wrote " << (dir / "raw.csv").string() << " only\n";
        return kExitFailure;
    }
    const Json analysed = results.value("results", Json{});
    if (!analysed.is_object()) {
        err << "gyrocal: session " << a.session << " is finished but the daemon sent no results\n";
        return kExitFailure;
    }
    if (!write_atomically(dir / "results.json", analysed.dump(2) + "\n", err)) {
        return kExitFailure;
    }
    Json certificate;
    if (code = exchange(*connection, control::CertificateRequest{a.session}, certificate, err);
        code != kExitOk) {
        return code;
    }
    const auto pdf = pdf_of(certificate, err);
    if (!pdf || !write_atomically(dir / "certificate.pdf", *pdf, err)) {
        return kExitFailure;
    }
    Json dcc;
    if (code = exchange(*connection, control::CertificateRequest{a.session, true}, dcc, err);
        code != kExitOk) {
        return code;
    }
    const auto xml = xml_of(dcc, err);
    if (!xml || !write_atomically(dir / "certificate.xml", *xml, err)) {
        return kExitFailure;
    }
    out << "wrote " << (dir / "raw.csv").string() << ", " << (dir / "results.json").string() << ", "
        << (dir / "certificate.pdf").string() << " and " << (dir / "certificate.xml").string()
        << ": " << status_of(certificate) << "\n";
    return kExitOk;
}

}  // namespace gyrocal::cli
