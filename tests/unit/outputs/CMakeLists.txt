# The outputs a finished session makes (procedures/outputs): raw.csv, results.json, the PDF and
# the DCC, from the readings handed in.
gyrocal_add_test(outputs_test LABEL unit
    SOURCES outputs_test.cpp
    LIBS gyrocal::outputs gyrocal::analysis nlohmann_json::nlohmann_json)
target_include_directories(outputs_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
