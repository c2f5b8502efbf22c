// The DCC's enveloped XML signature through libxmlsec1 (issue 30 item 3), and the laboratory's
// key and self-signed certificate through OpenSSL.

#include "gyrocal/report/dcc_signature.hpp"

#include <fcntl.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/rsa.h>
#include <openssl/x509.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xmlsec/crypto.h>
#include <xmlsec/errors.h>
#include <xmlsec/openssl/x509.h>
#include <xmlsec/templates.h>
#include <xmlsec/xmldsig.h>
#include <xmlsec/xmlsec.h>
#include <xmlsec/xmltree.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <mutex>

namespace gyrocal::report {

namespace {

// xmlSecInit and the crypto layer, once; never shut down (other threads may still verify).
bool xmlsec_ready(std::string& why) {
    static std::once_flag once;
    static std::string failure;
    std::call_once(once, [] {
        xmlInitParser();
        if (xmlSecInit() < 0) {
            failure = "xmlSecInit failed";
        } else if (xmlSecCheckVersion() != 1) {
            failure = "libxmlsec1's version is not the one this program was built with";
        } else if (xmlSecCryptoAppInit(nullptr) < 0 || xmlSecCryptoInit() < 0) {
            failure = "libxmlsec1's OpenSSL layer failed to initialise";
        }
        // Its errors are the results' messages: none on the standard streams (the daemon logs
        // through its own logger).
        xmlSecErrorsDefaultCallbackEnableOutput(0);
    });
    why = failure;
    return failure.empty();
}

struct DocFree {
    void operator()(xmlDoc* d) const { xmlFreeDoc(d); }
};
using Doc = std::unique_ptr<xmlDoc, DocFree>;
struct CtxFree {
    void operator()(xmlSecDSigCtx* c) const { xmlSecDSigCtxDestroy(c); }
};
struct MngrFree {
    void operator()(xmlSecKeysMngr* m) const { xmlSecKeysMngrDestroy(m); }
};

const xmlChar* xc(const char* s) {
    return reinterpret_cast<const xmlChar*>(s);
}

Result<Doc> parse(std::string_view xml) {
    std::string why;
    if (!xmlsec_ready(why)) {
        return make_error(Errc::fault, why);
    }
    Doc doc(xmlReadMemory(xml.data(), static_cast<int>(xml.size()), "certificate.xml", nullptr,
                          XML_PARSE_NONET));
    if (!doc || xmlDocGetRootElement(doc.get()) == nullptr) {
        return make_error(Errc::invalid_argument, "the DCC is not well-formed XML");
    }
    return doc;
}

std::string dump(xmlDoc* doc) {
    xmlChar* mem = nullptr;
    int size = 0;
    xmlDocDumpMemoryEnc(doc, &mem, &size, "UTF-8");
    std::string out(reinterpret_cast<const char*>(mem), static_cast<std::size_t>(size));
    xmlFree(mem);
    return out;
}

Result<void> write_new(const std::filesystem::path& file, const std::string& text, mode_t mode) {
    const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode);
    if (fd < 0) {
        return make_error(errno == EEXIST ? Errc::invalid_state : Errc::io,
                          file.string() + ": " +
                              (errno == EEXIST ? std::string{"exists; a key is never overwritten"}
                                               : std::string{std::strerror(errno)}));
    }
    bool ok = ::fchmod(fd, mode) == 0;
    for (std::size_t done = 0; ok && done < text.size();) {
        const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
        ok = n > 0;
        done += ok ? static_cast<std::size_t>(n) : 0;
    }
    ok = ok && ::fsync(fd) == 0;
    ::close(fd);
    if (!ok) {
        ::unlink(file.c_str());
        return make_error(Errc::io, file.string() + ": cannot write");
    }
    return {};
}

}  // namespace

Result<std::string> sign_dcc(std::string_view xml, const std::filesystem::path& key_pem,
                             const std::filesystem::path& cert_pem) {
    auto parsed = parse(xml);
    if (!parsed) {
        return parsed.error();
    }
    xmlDoc* doc = parsed.value().get();
    // dcc.xsd: ds:Signature comes last in digitalCalibrationCertificate, after dcc:document.
    xmlNode* sig = xmlSecTmplSignatureCreateNsPref(doc, xmlSecTransformExclC14NId,
                                                   xmlSecTransformRsaSha256Id, nullptr, xc("ds"));
    if (sig == nullptr || xmlAddChild(xmlDocGetRootElement(doc), sig) == nullptr) {
        return make_error(Errc::fault, "cannot make the signature's template");
    }
    xmlNode* ref =
        xmlSecTmplSignatureAddReference(sig, xmlSecTransformSha256Id, nullptr, xc(""), nullptr);
    xmlNode* key_info = xmlSecTmplSignatureEnsureKeyInfo(sig, nullptr);
    xmlNode* x509 = key_info == nullptr ? nullptr : xmlSecTmplKeyInfoAddX509Data(key_info);
    if (ref == nullptr ||
        xmlSecTmplReferenceAddTransform(ref, xmlSecTransformEnvelopedId) == nullptr ||
        xmlSecTmplReferenceAddTransform(ref, xmlSecTransformExclC14NId) == nullptr ||
        x509 == nullptr || xmlSecTmplX509DataAddSubjectName(x509) == nullptr ||
        xmlSecTmplX509DataAddCertificate(x509) == nullptr) {
        return make_error(Errc::fault, "cannot make the signature's template");
    }
    const std::unique_ptr<xmlSecDSigCtx, CtxFree> ctx(xmlSecDSigCtxCreate(nullptr));
    if (!ctx) {
        return make_error(Errc::fault, "cannot make libxmlsec1's signature context");
    }
    ctx->signKey =
        xmlSecCryptoAppKeyLoad(key_pem.c_str(), xmlSecKeyDataFormatPem, nullptr, nullptr, nullptr);
    if (ctx->signKey == nullptr) {
        return make_error(Errc::invalid_argument, key_pem.string() + ": not a PEM private key");
    }
    if (xmlSecCryptoAppKeyCertLoad(ctx->signKey, cert_pem.c_str(), xmlSecKeyDataFormatPem) < 0) {
        return make_error(Errc::invalid_argument,
                          cert_pem.string() + ": not the key's PEM X.509 certificate");
    }
    if (xmlSecDSigCtxSign(ctx.get(), sig) < 0) {
        return make_error(Errc::invalid_argument, "libxmlsec1 could not sign the DCC with " +
                                                      key_pem.string() +
                                                      " (an RSA key is needed: RSA-SHA256)");
    }
    return dump(doc);
}

Result<DccSigner> verify_dcc(std::string_view xml,
                             const std::optional<std::filesystem::path>& trusted_cert_pem) {
    auto parsed = parse(xml);
    if (!parsed) {
        return parsed.error();
    }
    xmlDoc* doc = parsed.value().get();
    xmlNode* sig = xmlSecFindNode(xmlDocGetRootElement(doc), xmlSecNodeSignature, xmlSecDSigNs);
    if (sig == nullptr) {
        return make_error(Errc::invalid_argument,
                          "the DCC has no ds:Signature (a draft, or a DCC issued unsigned)");
    }
    const std::unique_ptr<xmlSecKeysMngr, MngrFree> mngr(xmlSecKeysMngrCreate());
    if (!mngr || xmlSecCryptoAppDefaultKeysMngrInit(mngr.get()) < 0) {
        return make_error(Errc::fault, "cannot make libxmlsec1's keys manager");
    }
    if (trusted_cert_pem &&
        xmlSecCryptoAppKeysMngrCertLoad(mngr.get(), trusted_cert_pem->c_str(),
                                        xmlSecKeyDataFormatPem, xmlSecKeyDataTypeTrusted) < 0) {
        return make_error(Errc::invalid_argument,
                          trusted_cert_pem->string() + ": not a PEM X.509 certificate");
    }
    const std::unique_ptr<xmlSecDSigCtx, CtxFree> ctx(xmlSecDSigCtxCreate(mngr.get()));
    if (!ctx) {
        return make_error(Errc::fault, "cannot make libxmlsec1's signature context");
    }
    if (!trusted_cert_pem) {
        // No certificate given: the one the DCC carries is taken as it is (said in the result).
        ctx->keyInfoReadCtx.flags |= XMLSEC_KEYINFO_FLAGS_X509DATA_DONT_VERIFY_CERTS;
    }
    if (xmlSecDSigCtxVerify(ctx.get(), sig) < 0 || ctx->status != xmlSecDSigStatusSucceeded) {
        return make_error(Errc::invalid_argument,
                          trusted_cert_pem
                              ? "the DCC's signature fails, or its certificate is not " +
                                    trusted_cert_pem->string()
                              : std::string{"the DCC's signature fails: it was changed after it "
                                            "was signed"});
    }
    DccSigner signer;
    signer.trusted_given = trusted_cert_pem.has_value();
    xmlSecKeyDataPtr data = ctx->signKey == nullptr
                                ? nullptr
                                : xmlSecKeyGetData(ctx->signKey, xmlSecOpenSSLKeyDataX509Id);
    X509* cert = data == nullptr ? nullptr : xmlSecOpenSSLKeyDataX509GetKeyCert(data);
    if (cert != nullptr) {
        char line[512];
        X509_NAME_oneline(X509_get_subject_name(cert), line, sizeof line);
        signer.subject = line;
    }
    return signer;
}

Result<void> create_dcc_key(const std::filesystem::path& key_pem,
                            const std::filesystem::path& cert_pem, const std::string& common_name) {
    if (std::error_code ec;
        std::filesystem::exists(std::filesystem::symlink_status(cert_pem, ec))) {
        return make_error(Errc::invalid_state,
                          cert_pem.string() + ": exists; a key is never overwritten");
    }
    struct PkeyFree {
        void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
    };
    struct X509Free {
        void operator()(X509* x) const { X509_free(x); }
    };
    struct BioFree {
        void operator()(BIO* b) const { BIO_free(b); }
    };
    const std::unique_ptr<EVP_PKEY, PkeyFree> key(EVP_RSA_gen(3072));
    const std::unique_ptr<X509, X509Free> x(X509_new());
    if (!key || !x) {
        return make_error(Errc::fault, "cannot draw an RSA key");
    }
    unsigned char serial[16];
    ::arc4random_buf(serial, sizeof serial);
    serial[0] &= 0x7FU;  // a positive serial (RFC 5280 4.1.2.2)
    BIGNUM* bn = BN_bin2bn(serial, sizeof serial, nullptr);
    BN_to_ASN1_INTEGER(bn, X509_get_serialNumber(x.get()));
    BN_free(bn);
    X509_set_version(x.get(), 2);
    X509_gmtime_adj(X509_getm_notBefore(x.get()), 0);
    X509_gmtime_adj(X509_getm_notAfter(x.get()), 60L * 60 * 24 * 3653);
    X509_NAME* name = X509_get_subject_name(x.get());
    X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8,
                               reinterpret_cast<const unsigned char*>(common_name.c_str()), -1, -1,
                               0);
    X509_set_issuer_name(x.get(), name);
    X509_set_pubkey(x.get(), key.get());
    if (X509_sign(x.get(), key.get(), EVP_sha256()) <= 0) {
        return make_error(Errc::fault, "cannot sign the DCC key's certificate");
    }
    const auto pem = [](auto write) {
        const std::unique_ptr<BIO, BioFree> bio(BIO_new(BIO_s_mem()));
        write(bio.get());
        char* data = nullptr;
        const long size = BIO_get_mem_data(bio.get(), &data);
        return size > 0 ? std::string(data, static_cast<std::size_t>(size)) : std::string{};
    };
    const std::string key_text = pem([&](BIO* b) {
        PEM_write_bio_PrivateKey(b, key.get(), nullptr, nullptr, 0, nullptr, nullptr);
    });
    const std::string cert_text = pem([&](BIO* b) { PEM_write_bio_X509(b, x.get()); });
    if (auto r = write_new(key_pem, key_text, 0600); !r) {
        return r;
    }
    return write_new(cert_pem, cert_text, 0644);
}

}  // namespace gyrocal::report
