#pragma once
// The latch FIFO of a turntable's register map (docs/protocols.md "The latch FIFO"): the
// controller keeps its last latches, each with its position, time and status, so that a host
// whose trigger reaches the table's latch input (latch: hardware) reads a whole reading
// window's latches in one request at the window's end, not one round trip a latch. Shared by
// the simulator (which serves it) and the Modbus turntable driver (which reads it). Pure.
//
// The map names the capability register latch_fifo_depth, the read's clock latch_fifo_time_s
// and entry 0's fields latch_fifo_trigger_id, latch_fifo_position_deg, latch_fifo_latch_time_s
// and latch_fifo_status; entry k is entry 0 shifted by k × the entry's extent (the stride).
// Entry 0 is the newest latch; an entry not yet filled reads trigger id 0.

#include <optional>
#include <span>
#include <vector>

#include "gyrocal/api/protocol/register_map.hpp"

namespace gyrocal::protocol {

struct LatchFifoEntry {
    std::uint32_t trigger_id = 0;
    double position_deg = 0.0;
    double latch_time_s = 0.0;
    std::uint16_t status = 0;
};

struct LatchFifoLayout {
    RegisterField depth;   // latch_fifo_depth: entries held, 0 without a FIFO
    RegisterField time_s;  // latch_fifo_time_s: time_s at the read
    RegisterField trigger_id, position_deg, latch_time_s, status;  // entry 0's
    int entry_address = 0;                                         // entry 0's first register
    int stride = 0;                                                // registers one entry spans

    // [first_address(), end_address(n)): the registers of depth, time_s and n entries.
    int first_address() const;
    int end_address(int entries) const;
    // Entries that fit one read of `max_registers` (125 for function 03).
    int entries_in(int max_registers) const;
    // Entry k of `words`, read from first_address().
    LatchFifoEntry entry(std::span<const std::uint16_t> words, int k) const;
    // Writes entry k into `words` (from first_address()); false if a value does not fit.
    bool put_entry(std::span<std::uint16_t> words, int k, const LatchFifoEntry& e) const;
};

// The layout when the map has all six fields, else nullopt (a map without the FIFO).
std::optional<LatchFifoLayout> latch_fifo_layout(const RegisterMap& map);

}  // namespace gyrocal::protocol
