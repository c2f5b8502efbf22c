# cmake -DINPUT=file -DOUTPUT=file.cpp -DNAMESPACE=ns -DFUNCTION=name -P EmbedFile.cmake
# Writes OUTPUT defining `std::string_view NAMESPACE::FUNCTION()` over INPUT's bytes, so a file
# (the dashboard page) ships inside the binary and is served without touching the disk.
file(READ "${INPUT}" hex HEX)
string(LENGTH "${hex}" hex_length)
math(EXPR size "${hex_length} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," bytes "${hex}")
file(WRITE "${OUTPUT}.tmp"
"// Generated from ${INPUT} by cmake/EmbedFile.cmake: do not edit.
#include <string_view>
namespace ${NAMESPACE} {
namespace {
const char kBytes[] = {${bytes} '\\0'};
}  // namespace
std::string_view ${FUNCTION}() { return {kBytes, ${size}}; }
}  // namespace ${NAMESPACE}
")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
