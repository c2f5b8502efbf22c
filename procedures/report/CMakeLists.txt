# Renders analysis results: machine-readable JSON, the Appendix B table for people, and the
# certificate PDF (cairo).
add_library(gyrocal_report
    src/allan_json.cpp
    src/appendix_b_table.cpp
    src/certificate_data.cpp
    src/certificate_pdf.cpp
    src/pdf_page_allan.cpp
    src/pdf_page_budget.cpp
    src/pdf_page_results.cpp
    src/pdf_plots.cpp
    src/pdf_statements.cpp
    src/pdf_text_runs.cpp
    src/pdf_writer.cpp
    src/dcc_administrative.cpp
    src/dcc_results.cpp
    src/dcc_writer.cpp
    src/dcc_xml.cpp
    src/flag_text.cpp
    src/results_json.cpp
    src/statements.cpp)
add_library(gyrocal::report ALIAS gyrocal_report)
target_include_directories(gyrocal_report PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gyrocal_report
    PUBLIC gyrocal::analysis gyrocal::station nlohmann_json::nlohmann_json
    PRIVATE PkgConfig::CAIRO gyrocal_warnings)
