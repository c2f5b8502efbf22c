#pragma once
// Expressions in limits and parameters: numbers with units, $variables, + - * / and
// parentheses, e.g. "2 s + $stop / $rate". Dimensions are checked as the expression is
// evaluated: adding a time to an angle is an error at the operator's column.

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gyrocal/engine/quantity.hpp"

namespace gyrocal::engine {

struct ExpressionError {
    std::size_t offset = 0;  // byte offset in the expression text
    std::string message;
};

// Looks a variable up by name (without the '$'); nullptr when it is not defined.
using VariableLookup = std::function<const Value*(std::string_view name)>;

struct Evaluation {
    std::optional<Value> value;  // none when there was an error
    std::vector<ExpressionError> errors;
};

// Evaluates `text`. A text that is a single word ("up", "max") is a word value; a single
// $variable yields the variable's value, a word or a quantity. Every error found is listed
// (e.g. two undefined variables).
Evaluation evaluate(std::string_view text, const VariableLookup& lookup);

}  // namespace gyrocal::engine
