#pragma once
// What a resumed DEM run may change against its checkpoint: the physics (scene, contact law,
// settling, seed) must be the checkpoint's; the run length, threads, stability levels and
// outputs may differ (a finished run can be extended, issue 13). The records of the run so far
// are restored only when they were made with the same output settings.
#include "common/json_input.hpp"

#include <string>

namespace granseg::dem {

// InputError naming the first key at which the physics of `current` differs from the stored
// case of `checkpoint`.
void require_same_physics(const Json& stored, const Json& current, const std::string& checkpoint);

// True when `stored` and `current` have the same physics (they may differ in /dem/run,
// /dem/threads, /dem/stability and /dem/output).
bool same_physics(const Json& stored, const Json& current);

// The first key at which the record-shaping output settings differ, with both values ("" when
// they are the same).
std::string first_output_difference(const Json& stored, const Json& current);

}  // namespace granseg::dem
