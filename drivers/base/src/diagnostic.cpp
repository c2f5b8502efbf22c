#include "gyrocal/api/diagnostic.hpp"

#include <utility>

namespace gyrocal {

std::string SourceLocation::describe() const {
    std::string text = file.empty() ? std::string{"<input>"} : file;
    if (line > 0) {
        text += ':' + std::to_string(line);
        if (column > 0) {
            text += ':' + std::to_string(column);
        }
    }
    return text;
}

std::string Diagnostic::describe() const {
    std::string text = where.describe() + ": ";
    if (!field.empty()) {
        text += field + ": ";
    }
    text += message;
    return text;
}

namespace {
std::string join(const std::vector<Diagnostic>& diagnostics) {
    std::string text;
    for (const auto& d : diagnostics) {
        if (!text.empty()) {
            text += '\n';
        }
        text += d.describe();
    }
    return text;
}
}  // namespace

InputError::InputError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(join(diagnostics)), diagnostics_(std::move(diagnostics)) {}

InputError::InputError(Diagnostic diagnostic)
    : InputError(std::vector<Diagnostic>{std::move(diagnostic)}) {}

std::string InputError::summary() const {
    std::string text;
    for (const auto& d : diagnostics_) {
        text += (text.empty() ? "" : "; ") + d.describe();
    }
    return text;
}

void DiagnosticSink::add(SourceLocation where, std::string field, std::string message) {
    diagnostics_.push_back(Diagnostic{std::move(where), std::move(field), std::move(message)});
}

void DiagnosticSink::throw_if_any() {
    if (!diagnostics_.empty()) {
        throw InputError(std::exchange(diagnostics_, {}));
    }
}

}  // namespace gyrocal
