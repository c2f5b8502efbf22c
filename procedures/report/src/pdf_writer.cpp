#include "pdf_writer.hpp"

#include <algorithm>

#include "pdf_text_runs.hpp"

namespace gyrocal::report::pdf {

void Writer::font(double size, bool bold) {
    size_ = size;
    bold_ = bold;
    face(false);
}

double Writer::width(const std::string& s) {
    double w = 0.0;
    for (const auto& [run, cjk] : face_runs(s)) {
        face(cjk);
        cairo_text_extents_t e;
        cairo_text_extents(cr_, run.c_str(), &e);
        w += e.x_advance;
    }
    face(false);
    return w;
}

void Writer::show(const std::string& s) {
    for (const auto& [run, cjk] : face_runs(s)) {
        face(cjk);
        cairo_show_text(cr_, run.c_str());
    }
    face(false);
}

void Writer::text(double x, double baseline, const std::string& s) {
    cairo_move_to(cr_, x, baseline);
    show(s);
}

void Writer::text_right(double x, double baseline, const std::string& s) {
    text(x - width(s), baseline, s);
}

void Writer::text_centred(double x, double baseline, const std::string& s) {
    text(x - width(s) / 2.0, baseline, s);
}

std::vector<std::string> Writer::wrap(const std::string& s, double w) {
    return wrap_lines(s, w, [this](const std::string& t) { return width(t); });
}

void Writer::paragraph(const std::string& s, double size, bool bold, double indent) {
    font(size, bold);
    for (const auto& l : wrap(s, kContentW - indent)) {
        need(line_height());
        y_ += line_height();
        text(kMargin + indent, y_, l);
    }
}

void Writer::heading(const std::string& s) {
    need(60.0);  // a heading with at least a few lines under it, never alone at the foot
    y_ += 8.0;
    paragraph(s, 11.5, true);
    y_ += 3.0;
    rule(0.6);
    y_ += 2.0;
}

void Writer::rule(double w) {
    cairo_set_line_width(cr_, w);
    cairo_move_to(cr_, kMargin, y_ + 2.0);
    cairo_line_to(cr_, kMargin + kContentW, y_ + 2.0);
    cairo_stroke(cr_);
}

void Writer::table(const std::vector<double>& widths, const std::vector<std::string>& header,
                   const std::vector<std::vector<std::string>>& rows, double size) {
    const auto draw_row = [&](const std::vector<std::string>& cells, bool bold) {
        font(size, bold);
        std::vector<std::vector<std::string>> wrapped;
        std::size_t n = 1;
        for (std::size_t c = 0; c < cells.size(); ++c) {
            wrapped.push_back(wrap(cells[c], widths[c] - 6.0));
            n = std::max(n, wrapped.back().size());
        }
        need(line_height() * static_cast<double>(n) + 2.0);
        double x = kMargin;
        for (std::size_t c = 0; c < cells.size(); ++c) {
            for (std::size_t l = 0; l < wrapped[c].size(); ++l) {
                text(x, y_ + line_height() * static_cast<double>(l + 1), wrapped[c][l]);
            }
            x += widths[c];
        }
        y_ += line_height() * static_cast<double>(n) + 2.0;
    };
    draw_row(header, true);
    rule(0.5);
    y_ += 1.0;
    for (const auto& r : rows) {
        draw_row(r, false);
    }
    rule(0.3);
    y_ += 2.0;
}

void Writer::fields(const std::vector<std::pair<std::string, std::string>>& kv, double key_w) {
    for (const auto& [k, v] : kv) {
        font(9.5);
        need(line_height() * static_cast<double>(wrap(v, kContentW - key_w).size()));
        font(9.5, true);
        y_ += line_height();
        text(kMargin, y_, k);
        font(9.5);
        const auto lines = wrap(v, kContentW - key_w);
        for (std::size_t l = 0; l < lines.size(); ++l) {
            if (l > 0) {
                y_ += line_height();
            }
            text(kMargin + key_w, y_, lines[l]);
        }
    }
}

std::string Writer::L(const char* zh, const std::string& en) const {
    switch (in_.language) {
        case Language::zh:
            return zh;
        case Language::en:
            return en;
        case Language::zh_en:
            break;
    }
    return std::string{zh} + " " + en;
}

std::string Writer::fit(std::string s, double w) {
    if (width(s) <= w) {
        return s;
    }
    while (!s.empty() && width(s + "…") > w) {
        do {
            s.pop_back();
        } while (!s.empty() && (static_cast<unsigned char>(s.back()) & 0xC0) == 0x80);
        if (!s.empty() && static_cast<unsigned char>(s.back()) >= 0xC0) {
            s.pop_back();
        }
    }
    return s + "…";
}

std::string Writer::document_id() const {
    if (in_.status.issued) {
        return L("证书编号", "Certificate No.") + " " + in_.status.number;
    }
    return L("草稿", "DRAFT") + " · " + L("会话", "session") + " " + in_.identity.session_id;
}

std::string Writer::page_of(int n) const {
    const std::string i = std::to_string(n);
    const std::string total = std::to_string(pages_);
    std::string out;
    if (chinese()) {
        out = "第 " + i + " 页 共 " + total + " 页";
    }
    if (english()) {
        out += (out.empty() ? "" : " · ") + std::string{"page "} + i + " of " + total;
    }
    return out;
}

void Writer::begin_page(int n) {
    page_ = n;
    y_ = kMargin;
    cairo_set_source_rgb(cr_, 0.35, 0.35, 0.35);
    font(7.5);
    text(kMargin, kMargin - 18.0, L("校准证书", "Calibration certificate") + " · " + document_id());
    text_right(kMargin + kContentW, kMargin - 18.0, page_of(n));
    const std::string right = document_id() + " · " + page_of(n);
    text_right(kMargin + kContentW, kPageH - kMargin + 4.0, right);
    std::string left = (in_.laboratory.name.empty() ? std::string{} : in_.laboratory.name + " · ") +
                       in_.identity.instrument_model + " " + in_.identity.instrument_serial;
    text(kMargin, kPageH - kMargin + 4.0, fit(left, kContentW - width(right) - 12.0));
    cairo_set_source_rgb(cr_, 0.0, 0.0, 0.0);
}

void Writer::need(double height) {
    if (y_ + height > kBottom) {
        end_page();
        begin_page(page_ + 1);
    }
}

void Writer::face(bool cjk) {
    cairo_select_font_face(cr_, cjk ? kFontCjk : kFont, CAIRO_FONT_SLANT_NORMAL,
                           bold_ ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr_, size_);
}

}  // namespace gyrocal::report::pdf
