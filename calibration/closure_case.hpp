#pragma once
// A case file run with a fitted closure (`granseg solve CASE --closure closure.json`, and the same
// for `sweep`): the closure supplies the physics, the case what a user varies.
//
// The closure gives the preferred law's segregation terms and factors, its diffusion and its
// fitted kinematic tables (the runnable block fits/continuum when the closure has one, else
// closure_continuum_terms), and the mixture: H, d_S, R and c_mean (the DEM start's mean C_L).
// The case's own "continuum" block then overrides what it sets: H, c_mean, grid, initial, mode,
// time, solver and the like, so a sweep over composition or bed height runs with fitted laws.
// A kinematic table shorter than an overridden H keeps its top value above its last height (the
// continuum's table rule), so the fitted wall layer stays where it was fitted.
//
// Refused, as InputError naming the pointer and both files: a case that sets what the closure
// decides (segregation, diffusion, kinematics, factors), a case whose R or d_S differs from the
// closure's, and a closure whose law is not identifiable. The merged case is then parsed as any
// case, so a term whose field the closure lacks is named there.
#include "common/case_document.hpp"
#include "common/json_input.hpp"

#include <string>

namespace granseg::calibration {

// The case document `case_source` with its "continuum" block replaced by the merge described
// above; `closure` must already be validated (read_closure_file), `closure_origin` names it.
// The commands record closure_provenance() beside the resolved case in their outputs.
Json case_with_closure(const Json& case_source, const std::string& case_origin, const Json& closure,
                       const std::string& closure_origin);

// The case file at `case_path`, merged with the closure file at `closure_path` when that is not
// empty (read and validated into `closure`); the commands' one entry point for --closure.
CaseDocument load_case_with_closure(const std::string& case_path, const std::string& closure_path, Json& closure);

// {"path", "data_hash", "segregation_law", "diffusion_law"} of the closure, for the resolved case.
Json closure_provenance(const Json& closure, const std::string& closure_origin);

}  // namespace granseg::calibration
