# The Appendix B item catalogue and the result value every output renders (issue 23): pure
# data and text, no I/O. Depends on the base units and, privately, on the one rounding rule
# (metrology's JJF 1059.1 §5.3.8), which it does not copy.
add_library(gyrocal_results
    src/allan_items.cpp
    src/catalogue.cpp
    src/result_set.cpp)
add_library(gyrocal::results ALIAS gyrocal_results)
target_include_directories(gyrocal_results PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gyrocal_results
    PUBLIC gyrocal::base
    PRIVATE gyrocal::metrology gyrocal_warnings)
