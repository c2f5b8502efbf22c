#include "gyrocal/report/certificate_pdf.hpp"

#include <cairo-pdf.h>
#include <cairo.h>

#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "gyrocal/api/file_io.hpp"
#include "pdf_page_allan.hpp"
#include "pdf_pages.hpp"
#include "pdf_plots.hpp"
#include "pdf_writer.hpp"

namespace gyrocal::report {

namespace {

using pdf::draw_plot;
using pdf::kBottom;
using pdf::kMargin;
using pdf::kPageH;
using pdf::kPageW;
using pdf::kPlotsPerPage;
using pdf::make_plots;
using pdf::page_budget;
using pdf::page_results;
using pdf::Writer;

// cairo's stream sink: the PDF's bytes, in memory.
cairo_status_t append_to(void* closure, const unsigned char* data, unsigned int length) {
    auto* bytes = static_cast<std::vector<std::uint8_t>*>(closure);
    bytes->insert(bytes->end(), data, data + length);
    return CAIRO_STATUS_SUCCESS;
}

// Draws the certificate with "page i of `pages`" in the footers; returns the pages drawn.
int draw(cairo_surface_t* surface, const CertificateInput& in, int pages) {
    const auto plots = make_plots(in);
    cairo_t* cr = cairo_create(surface);
    Writer w(cr, in, pages);
    w.begin_page(1);
    page_results(w, in);
    w.end_page();
    w.begin_page(w.page() + 1);
    page_budget(w, in);
    w.end_page();
    const int first_plot_page = w.page() + 1;
    int drawn = w.page();
    const double slot = (kBottom - kMargin) / kPlotsPerPage;
    for (std::size_t i = 0; i < plots.size(); ++i) {
        const auto on_page = static_cast<int>(i % kPlotsPerPage);
        if (on_page == 0) {
            w.begin_page(first_plot_page + static_cast<int>(i / kPlotsPerPage));
            drawn = w.page();
        }
        draw_plot(w, plots[i], kMargin + slot * on_page, slot);
        if (on_page == kPlotsPerPage - 1 || i + 1 == plots.size()) {
            w.end_page();
        }
    }
    // Issue 27: the supplementary Allan-deviation page, after the plots, only with a record.
    if (in.result->allan) {
        w.begin_page(drawn + 1);
        pdf::page_allan(w, in);
        w.end_page();
        drawn = w.page();
    }
    cairo_destroy(cr);
    return drawn;
}

// Two passes: the text pages grow with the session (flags, records), so the first pass, on a
// recording surface that writes nothing, counts the pages for the second's footers.
int measure_pages(const CertificateInput& in) {
    cairo_surface_t* measure = cairo_recording_surface_create(CAIRO_CONTENT_COLOR_ALPHA, nullptr);
    const int pages = draw(measure, in, 0);
    cairo_surface_destroy(measure);
    return pages;
}

void draw(cairo_surface_t* surface, const CertificateInput& in) {
    draw(surface, in, measure_pages(in));
}

// cairo keeps every font face it has used, and with them FreeType's faces over the font files:
// Noto Sans CJK's two weights are 2 × 19 MB collections, whose pages, once the PDF's subset is
// taken from them, stay in the daemon's resident memory for good (54 MB measured after one
// certificate, against 18 MB in English). So each drawing holds this lock, the process's only
// use of cairo, and lets cairo's caches go when it is done: a certificate costs a few
// milliseconds of font loading more, and the daemon returns to its idle size.
class DrawingLock {
  public:
    DrawingLock() : lock_(mutex()) {}
    ~DrawingLock() { cairo_debug_reset_static_data(); }
    DrawingLock(const DrawingLock&) = delete;
    DrawingLock& operator=(const DrawingLock&) = delete;

  private:
    static std::mutex& mutex() {
        static std::mutex m;
        return m;
    }
    std::lock_guard<std::mutex> lock_;
};

}  // namespace

int certificate_page_count(const CertificateInput& in) {
    if (in.result == nullptr) {
        return 0;
    }
    const DrawingLock drawing;
    return measure_pages(in);
}

Result<std::vector<std::uint8_t>> render_certificate_pdf(const CertificateInput& in) {
    if (in.result == nullptr) {
        return make_error(Errc::invalid_state, "certificate without analysis results");
    }
    std::vector<std::uint8_t> bytes;
    std::optional<DrawingLock> drawing(std::in_place);
    cairo_surface_t* surface =
        cairo_pdf_surface_create_for_stream(append_to, &bytes, kPageW, kPageH);
    cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_TITLE,
                                   "Calibration certificate — optical gyro goniometer");
    cairo_pdf_surface_set_metadata(
        surface, CAIRO_PDF_METADATA_SUBJECT,
        ("session " + in.identity.session_id + ", serial " + in.identity.instrument_serial)
            .c_str());
    cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_CREATOR, "gyrocal");
    // The creation date is the certificate's own date, not the moment it was drawn: the same
    // session's readings give the same bytes, whenever (and however often) it is drawn.
    if (in.identity.date.size() == 10) {
        cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_CREATE_DATE,
                                       (in.identity.date + "T00:00:00Z").c_str());
    }
    draw(surface, in);
    cairo_surface_finish(surface);
    const cairo_status_t status = cairo_surface_status(surface);
    cairo_surface_destroy(surface);
    drawing.reset();  // every cairo object is gone: its caches may go
    if (status != CAIRO_STATUS_SUCCESS) {
        return make_error(Errc::io, std::string{"cannot draw the certificate: "} +
                                        cairo_status_to_string(status));
    }
    return bytes;
}

Result<void> write_certificate_pdf(const CertificateInput& in, const std::filesystem::path& file) {
    auto pdf = render_certificate_pdf(in);
    if (!pdf) {
        return pdf.error();
    }
    const auto& bytes = pdf.value();
    return write_file_atomically(
        file, std::string_view{reinterpret_cast<const char*>(bytes.data()), bytes.size()});
}

}  // namespace gyrocal::report
