#pragma once
// The closure file: fitted closures as JSON, the hand-off from calibration to the continuum.
//   { "schema": 1, "kind": "granseg.closure",
//     "mixture": {"d_S", "R", "H"},
//     "segregation": {"law", "parameters": {name: {value, standard_error, unit}}, "parameter_order",
//                     "covariance", "quality": {n, rss, r_squared, aic, identifiable, reason}, "model"},
//     "diffusion": {same shape, law "shear_rate" (A) or "temperature" (B)},
//     "kinematics": {"shear_rate"|"temperature"|"pressure"|"solid_fraction": {"z": [...], "value": [...]}},
//     "fits": {...free-form: velocity fit, temperature law, candidate laws, held-out scores...},
//     "data_hash", "settings", "provenance" }
// read_closure_file() validates every key (JSON pointer and value in each message, unknown keys
// rejected with "did you mean"); closure_continuum_terms() turns a closure into the continuum
// block's terms and kinematic tables, so the app can merge it into a case (the continuum library
// does not depend on calibration).
#include "calibration/kinematics_fit.hpp"
#include "calibration/least_squares.hpp"
#include "common/json_input.hpp"

#include <string>

namespace granseg::calibration {

constexpr long closure_schema_version = 1;

struct ClosureContent {
  double d_S = 1.0, R = 1.5, H = 25.0;
  std::string segregation_law;  // a name from segregation_laws()
  FitResult segregation;
  std::string diffusion_law;  // "shear_rate" or "temperature"
  FitResult diffusion;
  Table1D shear_rate, temperature, pressure, solid_fraction;  // empty tables are left out
  Json fits = Json::object();                                 // supporting fits (free-form)
  std::string data_hash;                                      // hash_text() of the data the fits came from
  Json settings = Json::object();                             // resolved calibration settings
};

// The closure document, with provenance. RunError if a value that goes into it is not finite
// (a non-identifiable fit is stored with nulls and its reason, never with NaN).
Json make_closure_json(const ClosureContent& content);

// Atomic write (temporary name, then rename); validates first.
void write_closure_file(const std::string& path, const Json& closure);

// Reads and validates; InputError "<path>: /segregation/parameters/S/value: expected ..., got ...".
Json read_closure_file(const std::string& path);
// Validation of a document; `origin` prefixes every message.
void validate_closure(const Json& closure, const std::string& origin);

// {"segregation": [...], "factors": {...}, "diffusion": {...}, "kinematics": {...}} in the
// continuum block's format (continuum/CASE.md). InputError when a fit is not identifiable.
Json closure_continuum_terms(const Json& closure, const std::string& origin);

}  // namespace granseg::calibration
