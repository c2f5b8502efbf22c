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

}  // namespace gyrocal::report
