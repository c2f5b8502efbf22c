#include "gyrocal/api/protocol/latch_fifo.hpp"

#include <algorithm>
#include <array>

namespace gyrocal::protocol {

namespace {

// `f` of entry k: its address shifted by k strides.
RegisterField shifted(const RegisterField& f, int k, int stride) {
    RegisterField g = f;
    g.address += k * stride;
    return g;
}

}  // namespace

int LatchFifoLayout::first_address() const {
    return std::min({depth.address, time_s.address, entry_address});
}

int LatchFifoLayout::end_address(int entries) const {
    return std::max({depth.end_address(), time_s.end_address(), entry_address + entries * stride});
}

int LatchFifoLayout::entries_in(int max_registers) const {
    int n = 0;
    while (end_address(n + 1) - first_address() <= max_registers) {
        ++n;
    }
    return n;
}

LatchFifoEntry LatchFifoLayout::entry(std::span<const std::uint16_t> words, int k) const {
    const auto get = [&](const RegisterField& f) {
        const RegisterField g = shifted(f, k, stride);
        return decode_field(g, words.subspan(static_cast<std::size_t>(g.address - first_address()),
                                             word_count(g.type)));
    };
    LatchFifoEntry e;
    e.trigger_id = static_cast<std::uint32_t>(get(trigger_id));
    e.position_deg = get(position_deg);
    e.latch_time_s = get(latch_time_s);
    e.status = static_cast<std::uint16_t>(get(status));
    return e;
}

bool LatchFifoLayout::put_entry(std::span<std::uint16_t> words, int k,
                                const LatchFifoEntry& e) const {
    const auto put = [&](const RegisterField& f, double v) {
        const RegisterField g = shifted(f, k, stride);
        return encode_field(g, v,
                            words.subspan(static_cast<std::size_t>(g.address - first_address()),
                                          word_count(g.type)))
            .ok();
    };
    return put(trigger_id, e.trigger_id) && put(position_deg, e.position_deg) &&
           put(latch_time_s, e.latch_time_s) && put(status, e.status);
}

std::optional<LatchFifoLayout> latch_fifo_layout(const RegisterMap& map) {
    const std::array<const char*, 6> names = {"latch_fifo_depth",        "latch_fifo_time_s",
                                              "latch_fifo_trigger_id",   "latch_fifo_position_deg",
                                              "latch_fifo_latch_time_s", "latch_fifo_status"};
    std::array<const RegisterField*, 6> f{};
    for (std::size_t i = 0; i < names.size(); ++i) {
        f[i] = map.find(names[i]);
        if (f[i] == nullptr) {
            return std::nullopt;
        }
    }
    LatchFifoLayout l{*f[0], *f[1], *f[2], *f[3], *f[4], *f[5], 0, 0};
    int lo = 0x10000;
    int hi = 0;
    for (const RegisterField* e : {f[2], f[3], f[4], f[5]}) {
        lo = std::min(lo, e->address);
        hi = std::max(hi, e->end_address());
    }
    l.entry_address = lo;
    l.stride = hi - lo;
    return l;
}

}  // namespace gyrocal::protocol
