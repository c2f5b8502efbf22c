#pragma once
// The outputs moved to procedures/outputs (issue 29.3); the daemon's code keeps its
// session:: names for them through this header.

#include "gyrocal/outputs/outputs.hpp"

namespace gyrocal::session {

using outputs::CertificateContext;
using outputs::make_outputs;
using outputs::Outputs;
using outputs::OutputsInput;
using outputs::procedure_text;
using outputs::raw_csv;
using outputs::SessionIdentity;
using outputs::software_version;
using outputs::standards_used;
using outputs::utc_date;

}  // namespace gyrocal::session
