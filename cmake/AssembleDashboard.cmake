# cmake -DDIR=assets -DOUTPUT=dashboard.html -P AssembleDashboard.cmake
# The dashboard page as served: DIR/dashboard.html with each "@include NAME" line (a CSS or JS
# comment) replaced by DIR/NAME, so the sources stay under 1,000 lines a file and the page is
# still one self-contained file (docs/console.md "The dashboard").
file(READ "${DIR}/dashboard.html" page)
foreach(part dashboard.css dashboard-lang.js dashboard-day.js)
    file(READ "${DIR}/${part}" text)
    if(part MATCHES "\\.css$")
        set(marker "/* @include ${part} */\n")
    else()
        set(marker "  // @include ${part}\n")
    endif()
    string(FIND "${page}" "${marker}" at)
    if(at EQUAL -1)
        message(FATAL_ERROR "${DIR}/dashboard.html has no line '${marker}'")
    endif()
    string(REPLACE "${marker}" "${text}" page "${page}")
endforeach()
file(WRITE "${OUTPUT}.tmp" "${page}")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
