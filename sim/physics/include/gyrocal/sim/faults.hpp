#pragma once
// Link-level fault switches, set by tests (or the sim's control) at run time and read by the
// protocol servers before each reply. Atomics: the setter and the server thread differ.
// Physical faults (stall, e-stop, temperature, counter wrap) are SimStation methods instead.

#include <atomic>

namespace gyrocal::sim {

struct LinkFaults {
    std::atomic<int> drop_replies{0};       // swallow the next N replies
    std::atomic<int> delay_ms{0};           // delay every reply by this much real time
    std::atomic<int> corrupt_replies{0};    // corrupt the CRC/checksum of the next N replies
    std::atomic<int> exception_replies{0};  // Modbus: answer the next N with an exception
    std::atomic<int> garbage_replies{0};    // line/serial: precede the next N replies with garbage
    std::atomic<int> close_next{0};         // close the connection instead of the next reply
    std::atomic<bool> silent{false};        // stop answering altogether (until cleared)
    std::atomic<int> lose_frames{0};   // CAN/serial: drop the next N samples (CAN: both frames)
    std::atomic<int> error_frames{0};  // CAN: send N bus-off error frames
    // Modbus: refuse function 23 (read/write multiple) with exception 01, as a controller
    // without it does (docs/protocols.md "One round trip"): the driver's fallback.
    std::atomic<bool> no_write_read{false};
    // Line protocol: hang up instead of the next N replies to a command (a request that is no
    // query: MVR, TRG, …), which the controller has executed: a hang-up a host must resolve.
    std::atomic<int> close_after_command{0};
    // Line protocol: damage the checksum of the next N replies to a command (not a query).
    std::atomic<int> corrupt_command_replies{0};

    // Takes one from a counter if it is positive: true when this reply is to be faulted.
    static bool take(std::atomic<int>& counter) {
        int v = counter.load();
        while (v > 0) {
            if (counter.compare_exchange_weak(v, v - 1)) {
                return true;
            }
        }
        return false;
    }
    void clear() {
        drop_replies = 0;
        delay_ms = 0;
        corrupt_replies = 0;
        exception_replies = 0;
        garbage_replies = 0;
        close_next = 0;
        silent = false;
        lose_frames = 0;
        error_frames = 0;
        no_write_read = false;
        close_after_command = 0;
        corrupt_command_replies = 0;
    }
};

}  // namespace gyrocal::sim
