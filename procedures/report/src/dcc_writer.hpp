#pragma once
// The DCC's writing machinery (dcc_xml.hpp): the checks every text and number passes before it
// enters the document (XML 1.0's characters, D-SI's number forms, xs:date), the element writer,
// and the document's context. Private to the report library; one document per Doc, one thread.

#include <charconv>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gyrocal/report/certificate_data.hpp"
#include "gyrocal/report/dcc_xml.hpp"

namespace gyrocal::report::dcc {

inline constexpr const char* kNotStated = "not stated";

// `s` checked (DccError naming `field` otherwise), with & < > " ' as references, and a
// carriage return as &#13; (a parser would otherwise turn it into a line feed).
std::string escaped(std::string_view field, std::string_view s);
// dcc:notEmptyStringType is "[^\s]+(\s+[^\s]+)*": no white space at either end.
std::string trimmed(std::string_view s);
std::string or_not_stated(std::string_view s);
// Numbers: the shortest text that reads back as the same double (std::to_chars), which
// carries every digit %.17g would and none of its noise. Results are given as measured, and
// expanded uncertainties as reported (two significant digits, rounded up, JJF 1059.1 §5.3.8),
// the U the PDF states and the conformity statements used.
std::string number(std::string_view field, double v,
                   std::chars_format format = std::chars_format::general);
// si:kValueType is "\+?(([1-9]\d*\.\d*)|([1-9]\d*))" and si:probabilityValueType has no
// exponent: both in fixed notation.
std::string coverage_factor(std::string_view field, double k);
std::string probability(std::string_view field, double p);
// xs:date: YYYY-MM-DD, a day of the calendar.
std::string date(std::string_view field, std::string_view s);

// Builds the document: elements open and close in order, every text is checked and escaped.
// Attributes are literals of this file only.
class Xml {
  public:
    Xml() { out_ = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"; }

    void open(std::string_view tag, std::string_view attributes = {}) {
        indent();
        out_ += '<';
        out_ += tag;
        out_ += attributes;
        out_ += ">\n";
        open_.emplace_back(tag);
    }
    void close() {
        const std::string tag = std::move(open_.back());
        open_.pop_back();
        indent();
        out_ += "</" + tag + ">\n";
    }
    // <tag>text</tag>, `field` naming the text in an error.
    void leaf(std::string_view tag, std::string_view field, std::string_view text,
              std::string_view attributes = {}) {
        indent();
        out_ += '<';
        out_ += tag;
        out_ += attributes;
        out_ += '>';
        out_ += escaped(field, text);
        out_ += "</";
        out_ += tag;
        out_ += ">\n";
    }
    std::string take() && { return std::move(out_); }

  private:
    void indent() { out_.append(2 * open_.size(), ' '); }

    std::string out_;
    std::vector<std::string> open_;
};

// A fixed label in the certificate's languages.
struct Label {
    const char* zh;
    const char* en;
};

struct Langs {
    bool zh = true;
    bool en = true;
};

Langs langs_of(Language l);

// Context of one document.
struct Doc {
    Xml x;
    const CertificateInput& in;
    Langs langs;
};

// dcc:textType from a label: one dcc:content per language.
void label(Doc& d, std::string_view tag, Label l);
// dcc:textType or dcc:richContentType from free text (the input's, or an English note): one
// dcc:content without a language.
void text(Doc& d, std::string_view tag, std::string_view field, std::string_view value);
// dcc:contactType (or contactNotStrictType): a name and, as free text, an address.
void contact(Doc& d, std::string_view tag, std::string_view field, const std::string& name,
             const std::string& address, bool location_required);
void identification(Doc& d, const char* issuer, std::string_view field, const std::string& value,
                    const char* name);

// The document's parts (dcc_administrative.cpp, dcc_results.cpp).
void software(Doc& d);  // dcc:software: gyrocal and its release
void administrative_data(Doc& d);
void measurement_results(Doc& d);

}  // namespace gyrocal::report::dcc
