#include "gyrocal/report/certificate_data.hpp"

namespace gyrocal::report {

const char* to_string(Language language) {
    switch (language) {
        case Language::zh:
            return "zh";
        case Language::en:
            return "en";
        case Language::zh_en:
            break;
    }
    return "zh-en";
}

std::optional<Language> parse_language(const std::string& text) {
    if (text == "zh-en") {
        return Language::zh_en;
    }
    if (text == "zh") {
        return Language::zh;
    }
    if (text == "en") {
        return Language::en;
    }
    return std::nullopt;
}

std::string grouped_key_fingerprint(std::string_view hex) {
    std::string out = "SHA256:";
    for (std::size_t i = 0; i < hex.size(); i += 8) {
        out += (i == 0 ? "" : " ") + std::string{hex.substr(i, 8)};
    }
    return out;
}

}  // namespace gyrocal::report
