#include "gyrocal/api/pointing.hpp"

namespace gyrocal {

std::string_view to_string(Pointing pointing) {
    switch (pointing) {
        case Pointing::up:
            return "up";
        case Pointing::north:
            return "north";
        case Pointing::south:
            return "south";
        case Pointing::east:
            return "east";
        case Pointing::west:
            return "west";
    }
    return "?";
}

std::optional<Pointing> parse_pointing(std::string_view text) {
    for (Pointing p :
         {Pointing::up, Pointing::north, Pointing::south, Pointing::east, Pointing::west}) {
        if (text == to_string(p)) {
            return p;
        }
    }
    return std::nullopt;
}

}  // namespace gyrocal
