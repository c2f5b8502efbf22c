#pragma once
// The certificate's plots: their data, taken from the analysis result and the raw readings
// (E with ±U bars, Rᵢ, the Bs series, Cv and Cg per point), and their drawing on a page of the
// writer. A plot whose data is absent is left out.

#include <string>
#include <vector>

#include "gyrocal/report/certificate_data.hpp"
#include "pdf_writer.hpp"

namespace gyrocal::report::pdf {

inline constexpr int kPlotsPerPage = 3;

struct Series {
    std::string label;
    std::vector<double> x;
    std::vector<double> y;
    std::vector<double> err;  // ± half-length of an error bar at each point; empty for none
};

struct Plot {
    std::string title;
    std::string x_label;
    std::string y_label;
    std::vector<Series> series;
    std::string note;         // one line under the title
    bool angle_axis = false;  // x is a calibration point: 0…360° in 60° steps
};

// The plots `in` has, in the order E, R, Bs, Cv, Cg.
std::vector<Plot> make_plots(const CertificateInput& in);

// Draws `p` in the slot of `height` from `top` on the current page.
void draw_plot(Writer& w, const Plot& p, double top, double height);

}  // namespace gyrocal::report::pdf
