#pragma once
// The provenance block every granseg HDF5 file carries, laid out so that H5MD readers and
// h5py users find it: /h5md (creator, version), /provenance/json, /parameters/case (the fully
// resolved case as JSON), /parameters/case_hash and /parameters/seed.
#include "common/h5file.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>

namespace granseg {

void write_output_stamp(H5File& file, const nlohmann::json& resolved_case, std::optional<std::uint64_t> seed);

// The resolved case stored by write_output_stamp (InputError if the file has none).
nlohmann::json read_stamped_case(const H5File& file);

}  // namespace granseg
