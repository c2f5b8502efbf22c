#pragma once
// The certificate's page writer: text, paragraphs, headings, tables and key/value fields on
// A4 pages drawn with cairo, each page with its running header and footer (the certificate's
// number and "page i of n", 17025 7.8.2.1 d). Text flows on to a new page at the footer, so a
// page that grows (more flags, a longer budget) never runs into it; draw() in
// certificate_pdf.cpp measures the pages in a first pass for the footers' n.
//
// Lifecycle: made over a cairo context for one drawing of one certificate; begin_page() and
// end_page() bracket each page. One thread (the one drawing, under the drawing lock).

#include <cairo.h>

#include <string>
#include <utility>
#include <vector>

#include "gyrocal/report/certificate_data.hpp"

namespace gyrocal::report::pdf {

// A4 in PostScript points, 20 mm margins.
inline constexpr double kPageW = 595.276;
inline constexpr double kPageH = 841.890;
inline constexpr double kMargin = 56.69;
inline constexpr double kContentW = kPageW - 2.0 * kMargin;
inline constexpr double kBottom = kPageH - kMargin - 18.0;  // above the page footer
// DejaVu Sans has the ″ ° ᵢ ₆₀ glyphs; Noto Sans CJK SC (fonts-noto-cjk) the Chinese. cairo's
// text API takes one face at a time, so text is drawn in runs, each in the face that has it.
inline constexpr const char* kFont = "DejaVu Sans";
inline constexpr const char* kFontCjk = "Noto Sans CJK SC";
inline constexpr double kKeyWidth = 165.0;  // the key column of the certificate's fields

class Writer {
  public:
    Writer(cairo_t* cr, const CertificateInput& in, int pages) : cr_(cr), in_(in), pages_(pages) {}
    Writer(const Writer&) = delete;
    Writer& operator=(const Writer&) = delete;

    void font(double size, bool bold = false);
    double width(const std::string& s);
    // Draws `s` at the current point, run by run (each run advances the point).
    void show(const std::string& s);
    void text(double x, double baseline, const std::string& s);
    void text_right(double x, double baseline, const std::string& s);
    void text_centred(double x, double baseline, const std::string& s);

    // Splits text into lines no wider than `w` at the current font (pdf_text_runs.hpp).
    std::vector<std::string> wrap(const std::string& s, double w);

    // Noto Sans CJK's boxes are 1.45 em tall (DejaVu's 1.16): lines holding Chinese are set
    // at 1.5 em, so no line's glyphs reach into the next one's.
    double line_height() const { return size_ * (chinese() ? 1.5 : 1.35); }

    // A paragraph at the left margin from y_, wrapped to the content width.
    void paragraph(const std::string& s, double size, bool bold = false, double indent = 0.0);
    void heading(const std::string& s);
    void rule(double w);

    // A table: column widths (summing to at most the content width), a bold header and rows
    // whose cells wrap within their column.
    void table(const std::vector<double>& widths, const std::vector<std::string>& header,
               const std::vector<std::vector<std::string>>& rows, double size = 9.0);

    // Key/value lines: keys in a column of width `key_w`.
    void fields(const std::vector<std::pair<std::string, std::string>>& kv, double key_w = 120.0);

    // A label in the certificate's language(s): "校准日期 Calibration date", or one of them.
    std::string L(const char* zh, const std::string& en) const;
    bool chinese() const { return in_.language != Language::en; }
    bool english() const { return in_.language != Language::zh; }
    // `s` cut, with an ellipsis, to fit `w` at the current font.
    std::string fit(std::string s, double w);

    // "No. GC-2026-0001", or the draft's name: every page carries it (17025 7.8.2.1 d).
    std::string document_id() const;
    std::string page_of(int n) const;

    // Starts page `n` (1-based): the running header (the certificate's number) and footer
    // ("page i of n" with the number again, the laboratory and the instrument).
    void begin_page(int n);
    void end_page() { cairo_show_page(cr_); }

    // Continues on a new page when `height` more would run into the footer: a page of text
    // that grows (more flags, a longer budget) flows on, and the footer's "page i of n"
    // counts it (draw() measures the pages in a first pass).
    void need(double height);
    int page() const { return page_; }

    double& y() { return y_; }
    cairo_t* cr() { return cr_; }

  private:
    cairo_t* cr_;
    const CertificateInput& in_;
    int pages_;
    int page_ = 0;
    double y_ = kMargin;
    double size_ = 10.0;
    bool bold_ = false;

    void face(bool cjk);
};

}  // namespace gyrocal::report::pdf
