# The certificate PDF, checked with the real poppler tools (pdfinfo, pdftotext, pdftoppm).
gyrocal_add_test(report_test LABEL unit
    SOURCES
        appendix_b_table_test.cpp
        certificate_layout_test.cpp
        certificate_pdf_test.cpp
    LIBS gyrocal::report gyrocal::station)
target_include_directories(report_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# The DCC, validated by xmllint against the schemas in data/dcc and read back with libxml2's
# XPath.
gyrocal_add_test(report_dcc_test LABEL unit
    SOURCES dcc_xml_test.cpp certificate_statements_test.cpp one_result_test.cpp
            allan_outputs_test.cpp
    LIBS gyrocal::report gyrocal::station PkgConfig::LIBXML2)
target_include_directories(report_dcc_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
