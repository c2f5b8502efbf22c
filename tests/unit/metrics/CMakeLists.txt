# The /metrics page: the exposition writer's escaping and histograms, the page of a small input
# to the byte, and promtool's check of a rich one (docs/console.md "Metrics").
gyrocal_add_test(metrics_test LABEL unit
    SOURCES exposition_test.cpp metrics_test.cpp
    LIBS gyrocal::metrics)
target_include_directories(metrics_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
