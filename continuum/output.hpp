#pragma once
// The HDF5 file of one continuum run (docs/formats.md, section 4):
//   /observables/profiles/z                     cell centres [N]
//   /observables/profiles/c/{time [T], value [T][N]}
//   /observables/scalars/{SI,COM_L,COM_S}/{time, value}
//   /observables/run/{steps, stopped_early, stop_time, wall_seconds}
//   /h5md, /provenance/json, /parameters/{case, case_hash, seed}
// written through AtomicOutput; a non-finite value is a RunError and nothing is left behind.
#include "continuum/solver.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace granseg::continuum {

void write_continuum_output(const std::string& path, const ContinuumResult& result, const nlohmann::json& resolved_case,
                            std::optional<std::uint64_t> seed);

// RunError when any number of the result is not finite (checked before anything is written).
void check_finite(const ContinuumResult& result);

}  // namespace granseg::continuum
