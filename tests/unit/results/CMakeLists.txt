# The Appendix B catalogue and the result value's statements (issue 23.1/23.2).
gyrocal_add_test(results_test LABEL unit
    SOURCES
        catalogue_test.cpp
        result_set_test.cpp
    LIBS gyrocal::results)

# The renderers take every item from the result value: a supplementary item added by a row and
# a formula, here in the test tree, reaches results.json and the Appendix B table untouched.
gyrocal_add_test(results_render_test LABEL unit
    SOURCES supplementary_item_test.cpp
    LIBS gyrocal::report gyrocal::analysis nlohmann_json::nlohmann_json)
