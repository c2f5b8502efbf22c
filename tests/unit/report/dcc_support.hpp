#pragma once
// The DCC read back from outside, for the report tests: offline validation with xmllint
// against the schemas in data/dcc (their catalog maps dcc.xsd's imports; --nonet makes a
// missing mapping an error, not a download), and libxml2's XPath with dcc: and si:.

#include <gtest/gtest.h>
#include <libxml/parser.h>
#include <libxml/xpath.h>
#include <libxml/xpathInternals.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pdf_tools.hpp"

namespace gyrocal::test {

inline const std::filesystem::path kDccSchemas =
    std::filesystem::path{GYROCAL_SOURCE_DIR} / "data" / "dcc";

// xmllint is a test dependency (libxml2-utils): missing, the test fails and says so.
#define REQUIRE_XMLLINT()                                                            \
    ASSERT_EQ(::gyrocal::test::run_tool("command -v xmllint").status, 0)             \
        << "xmllint not found: install libxml2-utils (it is in GYROCAL_PACKAGES of " \
           "scripts/lib/common.sh)"

// Validates `xml` against data/dcc/dcc.xsd, offline: the catalog maps dcc.xsd's imports of
// SI_Format.xsd and xmldsig-core-schema.xsd to the files beside it, and --nonet makes a
// missing mapping an error rather than a download.
inline ToolRun validate_dcc(const std::string& xml, const std::filesystem::path& dir) {
    const std::filesystem::path file = dir / "certificate.xml";
    std::ofstream(file, std::ios::binary) << xml;
    return run_tool("XML_CATALOG_FILES=" + quoted(kDccSchemas / "catalog.xml") +
                    " xmllint --nonet --noout --schema " + quoted(kDccSchemas / "dcc.xsd") + " " +
                    quoted(file));
}

inline const xmlChar* xc(const char* s) {
    return reinterpret_cast<const xmlChar*>(s);
}

// A parsed document and XPath over it, with the prefixes dcc: and si:.
class XPathDoc {
  public:
    explicit XPathDoc(const std::string& xml)
        : doc_(xmlReadMemory(xml.data(), static_cast<int>(xml.size()), "certificate.xml", nullptr,
                             XML_PARSE_NONET)) {
        if (doc_ != nullptr) {
            ctx_ = xmlXPathNewContext(doc_);
            xmlXPathRegisterNs(ctx_, xc("dcc"), xc("https://ptb.de/dcc"));
            xmlXPathRegisterNs(ctx_, xc("si"), xc("https://ptb.de/si"));
            xmlXPathRegisterNs(ctx_, xc("ds"), xc("http://www.w3.org/2000/09/xmldsig#"));
        }
    }
    XPathDoc(const XPathDoc&) = delete;
    XPathDoc& operator=(const XPathDoc&) = delete;
    ~XPathDoc() {
        if (ctx_ != nullptr) {
            xmlXPathFreeContext(ctx_);
        }
        if (doc_ != nullptr) {
            xmlFreeDoc(doc_);
        }
    }
    bool ok() const { return ctx_ != nullptr; }

    // The text of every node `xpath` selects.
    std::vector<std::string> all(const std::string& xpath) const {
        std::vector<std::string> out;
        xmlXPathObjectPtr obj = xmlXPathEvalExpression(xc(xpath.c_str()), ctx_);
        if (obj == nullptr) {
            ADD_FAILURE() << "bad XPath " << xpath;
            return out;
        }
        if (obj->nodesetval != nullptr) {
            for (int i = 0; i < obj->nodesetval->nodeNr; ++i) {
                xmlChar* s = xmlNodeGetContent(obj->nodesetval->nodeTab[i]);
                out.emplace_back(s != nullptr ? reinterpret_cast<const char*>(s) : "");
                xmlFree(s);
            }
        }
        xmlXPathFreeObject(obj);
        return out;
    }
    // The text of the one node `xpath` selects ("" and a failure unless exactly one).
    std::string one(const std::string& xpath) const {
        const auto v = all(xpath);
        if (v.size() != 1) {
            ADD_FAILURE() << xpath << " selects " << v.size() << " nodes, not one";
            return {};
        }
        return v.front();
    }
    std::size_t count(const std::string& xpath) const { return all(xpath).size(); }

  private:
    xmlDocPtr doc_ = nullptr;
    xmlXPathContextPtr ctx_ = nullptr;
};

}  // namespace gyrocal::test
