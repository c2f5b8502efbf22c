#pragma once
// Whether a narrow gyro counter followed through a move by a stream could have wrapped unseen
// (issue 16.2, issue 24 "stream gaps by sample time"). Pure: the runner hands it the move's
// streamed samples, oldest first. A counter of 2^bits counts is unwrapped right only if
// successive samples differ by less than half its range (protocol/counter_unwrapper.hpp), so
// every gap between two samples in which the counter could turn by half its range is refused:
//   - by the samples' own times: a DAQ that stalls and resumes numbers its samples on, so no
//     sample is missing by its sequence, yet the counter turned on. GyroSample::t is when the
//     host received a sample, which after a stall of the host's own (a loaded machine, the
//     bytes waiting in the kernel) overstates when the DAQ took it; each sample's time is
//     therefore taken as the earliest its receipt and the stream's spacing allow, from the
//     newest back: s_i = min(t_i, s_(i+1) − (seq_(i+1) − seq_i)/f). A burst that arrives at
//     once was sampled at the stream's rate before it (no gap); a DAQ that did not sample
//     resumes at its spacing, and the gap stands;
//   - by the samples lost before one, (lost_before + 1)/f at the stream's rate f.

#include <optional>
#include <span>
#include <string>

#include "gyrocal/api/gyro_daq.hpp"

namespace gyrocal::runner {

// The reason the count cannot be trusted ("… s between the samples at … s and … s …"), or
// nullopt. counts_per_s: how fast the counter can turn during the move (K · rate, with margin);
// half_counts: 2^(bits−1).
std::optional<std::string> unseen_wrap(std::span<const drivers::GyroSample> samples, double rate_hz,
                                       double counts_per_s, double half_counts);

}  // namespace gyrocal::runner
