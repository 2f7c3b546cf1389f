#pragma once
// Builders of continuum cases for the tests: the benchmark anchor as JSON, parsed like a file.
#include "common/case_document.hpp"
#include "continuum/case.hpp"
#include "continuum/solver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <string>

#include <cmath>
#include <nlohmann/json.hpp>

namespace granseg::continuum::testing {

// H=25, c_mean=0.5, S=0.1, A=0.042, fixed dbar=1.25, gdot = 0.5 exp(-z/3) + 1e-3, inverse start.
inline nlohmann::json anchor_document(long cells = 200) {
  return nlohmann::json::parse(R"({
    "schema": 1, "name": "anchor", "seed": 1,
    "continuum": {
      "H": 25, "c_mean": 0.5, "R": 1.5,
      "grid": {"kind": "uniform", "cells": 200},
      "initial": {"kind": "inverse"},
      "kinematics": {"shear_rate": {"kind": "exponential", "gamma0": 0.5, "length": 3, "floor": 1e-3}},
      "segregation": [{"term": "shear_rate", "S": 0.1}],
      "diffusion": {"term": "shear_rate", "A": 0.042, "d_mean": 1.25},
      "time": {"t_end": 1e8, "outputs": 20, "first": 1e-2},
      "solver": {"rtol": 1e-8, "atol": 1e-12}
    }})")
      .patch(nlohmann::json::parse(R"([{"op": "replace", "path": "/continuum/grid/cells", "value": )" +
                                   std::to_string(cells) + "}]"));
}

inline ContinuumCase parse_document(const nlohmann::json& document) {
  CaseDocument doc = CaseDocument::from_json(document, "test");
  return parse_continuum_case(doc.block("continuum"));
}

inline ContinuumCase anchor_case(long cells = 200) { return parse_document(anchor_document(cells)); }

// The anchor with every kinematic field present and non-trivial (T = 0.7 gdot^1.5, a loaded
// hydrostatic pressure, a solid-fraction table), on a stretched grid.
inline ContinuumCase rich_case(long cells = 40) {
  ContinuumCase spec = anchor_case(cells);
  spec.grid.kind = GridSpec::Kind::stretched;
  spec.grid.ratio = 1.03;
  spec.kinematics.temperature = TemperatureSpec{TemperatureSpec::Kind::power_of_shear, 0.7, 1.5, {}};
  spec.kinematics.pressure = PressureSpec{};
  spec.kinematics.pressure->load = 3.0;
  spec.kinematics.solid_fraction =
      SolidFractionSpec{SolidFractionSpec::Kind::table, 0.6, {{0, 10, 25}, {0.55, 0.6, 0.58}}};
  return spec;
}

// The exact logistic with the given mass: c = 1 / (1 + exp(-(z - z0)/ell)).
inline double logistic_profile(double z, double H, double c_mean, double ell) {
  const double log_a =
      ell * 0 + std::log(std::expm1(H / ell) - std::expm1(c_mean * H / ell)) - std::log(std::expm1(c_mean * H / ell));
  const double z0 = ell * log_a;
  return 1.0 / (1.0 + std::exp(-(z - z0) / ell));
}

// `piece` occurs in `message` and does not run on into more of a number: "got 2" is not found
// in "got 25" or "got 2.5" (a needle that ends in a digit names that whole value).
inline bool contains_piece(const std::string& message, const std::string& piece) {
  for (std::size_t at = message.find(piece); at != std::string::npos; at = message.find(piece, at + 1)) {
    const std::size_t end = at + piece.size();
    const bool ends_in_digit = !piece.empty() && std::isdigit(static_cast<unsigned char>(piece.back()));
    if (!ends_in_digit || end == message.size() ||
        !(std::isdigit(static_cast<unsigned char>(message[end])) || message[end] == '.'))
      return true;
  }
  return false;
}

// Every record of `r` keeps the initial mass (relative) and 0 <= c <= 1, within the tolerances.
inline void expect_mass_and_bounds(const ContinuumResult& r, double mass_tolerance, double bound_tolerance,
                                   const std::string& label = "") {
  double m0 = 0.0;
  for (std::size_t i = 0; i < r.cells(); ++i) m0 += r.widths[i] * r.profile(0)[i];
  for (std::size_t k = 0; k < r.records(); ++k) {
    double m = 0.0, lo = 1.0, hi = 0.0;
    for (std::size_t i = 0; i < r.cells(); ++i) {
      const double c = r.profile(k)[i];
      m += r.widths[i] * c;
      lo = std::min(lo, c);
      hi = std::max(hi, c);
    }
    EXPECT_LT(std::fabs(m - m0) / m0, mass_tolerance) << label << " record " << k;
    EXPECT_GE(lo, -bound_tolerance) << label << " record " << k;
    EXPECT_LE(hi, 1.0 + bound_tolerance) << label << " record " << k;
  }
}

}  // namespace granseg::continuum::testing
