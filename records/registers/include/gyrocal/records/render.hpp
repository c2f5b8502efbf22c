#pragma once
// The registers as text tables and as JSON (`gyrocal records … [--json]`, and the records
// page's API, which serves the same JSON), and an instrument's K and E over time as a plot
// (PDF or SVG, with cairo as procedures/report draws the certificate's).

#include <filesystem>
#include <string>
#include <vector>

#include "gyrocal/records/registers.hpp"

namespace gyrocal::records {

// {"certificates": [...]} etc.: the rows' fields under their struct names; a missing
// figure is null.
std::string json_of(const std::vector<CertificateRow>& rows);
std::string json_of(const std::string& serial, const std::vector<Calibration>& rows);
std::string json_of(const std::vector<Standard>& rows);
std::string json_of(const std::string& serial, const std::vector<Use>& rows);
std::string json_of(const std::vector<Refusal>& rows);

// Aligned text tables, a header line first; "(none)" for no rows.
std::string table_of(const std::vector<CertificateRow>& rows);
std::string table_of(const std::vector<Calibration>& rows);
std::string table_of(const std::vector<Standard>& rows);
std::string table_of(const std::vector<Use>& rows);
std::string table_of(const std::vector<Refusal>& rows);

// Draws K (top) and E (bottom) against the calibration's date, each point with its U as an
// error bar, to `file` (.pdf or .svg, by its extension). False and `error` set on a failure.
bool plot_history(const std::string& serial, const std::vector<Calibration>& rows,
                  const std::filesystem::path& file, std::string& error);

}  // namespace gyrocal::records
