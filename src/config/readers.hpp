// config (internal): one reader per section; each validates what it reads and names the key at fault.
#pragma once

#include "gravel/config/config.hpp"
#include "section.hpp"

namespace gravel::config {

void read_run(Section& section, Run& run);
void read_initial(Section& section, Initial& initial);
void read_gravity(Section& section, Gravity& gravity);
void read_output(Section& section, const Run& run, Output& output);
void read_checkpoint(Section& section, Checkpoint& checkpoint);
void read_diagnostics(Section& section, Diagnostics& diagnostics);
void read_domain(Section& section, Domain& domain);
void read_analysis(Section& section, Analysis& analysis);
void read_contacts(Section& section, const Run& run, Contacts& contacts);
void read_handoff(Section& section, Handoff& handoff);

/// Fails if `key` is present although `condition` does not hold; `why` completes "... is given but <why>".
void forbid_unless(const Section& section, std::string_view key, bool condition, const std::string& why);

}  // namespace gravel::config
