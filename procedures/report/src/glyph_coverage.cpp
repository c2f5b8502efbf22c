#include "gyrocal/report/glyph_coverage.hpp"

#include <fontconfig/fontconfig.h>

#include <algorithm>
#include <cstdio>
#include <mutex>

#include "gyrocal/api/text.hpp"
#include "pdf_writer.hpp"

namespace gyrocal::report {

namespace {

// The character set of the installed font fontconfig matches for `family`, or null when the
// match is another family (the face is not installed: its coverage is unknown, not empty).
FcCharSet* charset_of(const char* family) {
    FcPattern* pattern = FcNameParse(reinterpret_cast<const FcChar8*>(family));
    if (pattern == nullptr) {
        return nullptr;
    }
    FcConfigSubstitute(nullptr, pattern, FcMatchPattern);
    FcDefaultSubstitute(pattern);
    FcResult result = FcResultNoMatch;
    FcPattern* match = FcFontMatch(nullptr, pattern, &result);
    FcPatternDestroy(pattern);
    if (match == nullptr) {
        return nullptr;
    }
    FcCharSet* copy = nullptr;
    FcChar8* matched_family = nullptr;
    FcCharSet* set = nullptr;
    if (FcPatternGetString(match, FC_FAMILY, 0, &matched_family) == FcResultMatch &&
        std::string_view{reinterpret_cast<const char*>(matched_family)} == family &&
        FcPatternGetCharSet(match, FC_CHARSET, 0, &set) == FcResultMatch) {
        copy = FcCharSetCopy(set);
    }
    FcPatternDestroy(match);
    return copy;
}

struct Faces {
    std::vector<FcCharSet*> sets;  // kept for the process's life: two small sets
};

const Faces& faces() {
    static Faces f;
    static std::once_flag once;
    std::call_once(once, [] {
        if (FcInit() == FcFalse) {
            return;
        }
        for (const char* family : {pdf::kFont, pdf::kFontCjk}) {
            if (FcCharSet* s = charset_of(family)) {
                f.sets.push_back(s);
            }
        }
    });
    return f;
}

bool whitespace(char32_t c) {
    return c == ' ' || c == 0x3000 || c == 0xA0 || (c >= 0x2000 && c <= 0x200B);
}

}  // namespace

std::vector<char32_t> undrawable_characters(std::string_view text) {
    std::vector<char32_t> out;
    const Faces& f = faces();
    if (f.sets.empty()) {
        return out;
    }
    for (const char32_t c : code_points(text)) {
        if (whitespace(c) || std::find(out.begin(), out.end(), c) != out.end()) {
            continue;
        }
        const bool drawn = std::any_of(f.sets.begin(), f.sets.end(), [&](FcCharSet* s) {
            return FcCharSetHasChar(s, static_cast<FcChar32>(c)) == FcTrue;
        });
        if (!drawn) {
            out.push_back(c);
        }
    }
    return out;
}

std::string code_point_list(const std::vector<char32_t>& codes) {
    std::string out;
    for (const char32_t c : codes) {
        char buf[16];
        std::snprintf(buf, sizeof buf, "U+%04X", static_cast<unsigned>(c));
        out += (out.empty() ? "" : ", ") + std::string{buf};
    }
    return out;
}

}  // namespace gyrocal::report
