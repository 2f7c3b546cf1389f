#pragma once
// The parsers of outside input as fuzz targets, shared by the deterministic fuzz tests
// (tests/calibration/test_fuzz_inputs.cpp) and the libFuzzer drivers (bench/fuzz/).
// Each target feeds one input to one parser the way the commands do, and returns the InputError
// message when the parser rejects it ("" when it accepts it). Any other exception leaves the
// target: for a fuzzer that is a finding, as is a crash, a hang or a sanitizer report. The
// contract checked is the README's: bad input ends in one InputError with a message (exit 2).
#include "calibration/bed_calibration.hpp"
#include "calibration/closure_file.hpp"
#include "calibration/dem_profiles.hpp"
#include "calibration/lammps_dump_reader.hpp"
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "continuum/case.hpp"
#include "continuum/sweep_set.hpp"
#include "dem/dem_output.hpp"
#include "dem/output_config.hpp"
#include "dem/scene_config.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace granseg::fuzz {

namespace fs = std::filesystem;

inline void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("fuzz: cannot write " + path.string());
}

// Runs `parse`; the InputError message when it rejects the input, "" when it accepts. An
// InputError without a message is no clear message: it is reported as a finding.
template <class Parse>
std::string rejection(Parse&& parse) {
  try {
    parse();
  } catch (const InputError& e) {
    if (std::string(e.what()).empty()) throw std::logic_error("InputError without a message");
    return e.what();
  }
  return "";
}

// The JSON case reader: the top level, then each stage's block that the input has, each on its
// own (a bad dem block must not hide a crash in the continuum block's reader).
inline std::string case_file(const std::string& bytes, const fs::path& scratch) {
  write_bytes(scratch, bytes);
  std::string first;
  const auto keep = [&first](std::string message) {
    if (first.empty()) first = std::move(message);
  };
  keep(rejection([&] {
    CaseDocument doc = CaseDocument::load(scratch.string());
    if (doc.has_block("dem")) {
      keep(rejection([&] { dem::parse_scene_config(doc.block("dem")); }));
      keep(rejection([&] { dem::parse_dem_output_config(doc.block("dem")); }));
    }
    if (doc.has_block("continuum")) keep(rejection([&] { continuum::parse_continuum_case(doc.block("continuum")); }));
    if (doc.has_block("report"))
      keep(rejection([&] { calibration::parse_bed_calibration_settings(doc.block("report")); }));
  }));
  return first;
}

// The closure file reader, and the conversion of a closure into continuum terms that every
// command taking a closure file does next.
inline std::string closure_file(const std::string& bytes, const fs::path& scratch) {
  write_bytes(scratch, bytes);
  return rejection([&] {
    const Json closure = calibration::read_closure_file(scratch.string());
    calibration::closure_continuum_terms(closure, scratch.string());
  });
}

// The LAMMPS dump reader with the types of granseg's own export (small=1, large=2, wall=3).
inline std::string lammps_dump(const std::string& bytes, const fs::path& scratch) {
  write_bytes(scratch, bytes);
  return rejection([&] {
    calibration::DumpReadOptions options;
    options.types = calibration::TypeMap::parse("small=1,large=2,wall=3", "--types");
    calibration::read_lammps_dump(scratch.string(), options);
  });
}

// The granseg HDF5 DEM reader as `granseg calibrate DEM.h5` and `compare` use it: the stored case,
// the bed profiles and displacement sums, and the particle snapshots.
inline std::string dem_file(const std::string& bytes, const fs::path& scratch) {
  write_bytes(scratch, bytes);
  return rejection([&] {
    calibration::is_hdf5_file(scratch.string());
    const calibration::StoredDemCase stored = calibration::read_stored_dem_case(scratch.string());
    calibration::load_bed_data(scratch.string(), calibration::bed_scene(stored.scene), 0.5, 0.5);
    dem::read_snapshots(scratch.string(), true);
  });
}

// One `--set` text of `granseg sweep` against a base case (its source and resolved documents).
inline std::string sweep_set(const std::string& text, const Json& base_source, const Json& resolved) {
  return rejection([&] {
    Json base = base_source;
    const continuum::SweepParameter parameter = continuum::parse_sweep_set(text, base, resolved);
    continuum::check_sweep_combination({parameter}, false);
  });
}

}  // namespace granseg::fuzz
