// sim: SIGTERM / SIGINT / SIGUSR1 handling — the run finishes its step, checkpoints and exits.
#pragma once

namespace gravel::sim {

/// Installs the handlers (idempotent). A batch system's SIGTERM (or `srun --signal=USR1@120`) then
/// makes the run write a checkpoint at the next step boundary instead of dying mid-write.
void install_stop_handlers();

/// The signal number received so far, 0 if none.
[[nodiscard]] int stop_requested();

}  // namespace gravel::sim
