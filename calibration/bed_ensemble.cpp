#include "calibration/bed_ensemble.hpp"

#include "common/errors.hpp"
#include "common/linear_interpolation.hpp"
#include "common/provenance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>

namespace granseg::calibration {

namespace {

bool close_relative(double a, double b, double tolerance) {
  return std::abs(a - b) <= tolerance * std::max(std::abs(a), std::abs(b));
}

// The members must be realisations of one case.
void require_same_case(const std::vector<std::string>& paths, const std::vector<StoredDemCase>& stored) {
  std::vector<Json> reduced;
  for (const auto& member : stored) reduced.push_back(case_without_realisation_keys(member.resolved));
  require_same_reduced_case(
      paths, reduced, "the realisations of an ensemble must be the same case but for the seed",
      [](const std::string& pointer) {
        return pointer == "/dem/mixture/start"
                   ? std::string(" (two starts of one mixture: --pool-starts fits one law to both)")
                   : std::string();
      });
}

// The records all members share; their times must agree record by record.
std::size_t common_records(const std::vector<std::string>& paths, const std::vector<BedData>& members,
                           std::ostream* log) {
  std::size_t common = members.front().records(), shortest = 0, longest = 0;
  for (std::size_t m = 1; m < members.size(); ++m) {
    if (members[m].records() < common) {
      common = members[m].records();
      shortest = m;
    }
    if (members[m].records() > members[longest].records()) longest = m;
  }
  for (std::size_t m = 1; m < members.size(); ++m)
    for (std::size_t k = 0; k < common; ++k)
      if (!close_relative(members[m].times[k], members.front().times[k], 1e-9))
        throw InputError(paths[m] + ": /observables/profiles/phi/time[" + std::to_string(k) +
                         "] = " + format_number(members[m].times[k]) + ", but " + paths.front() + " has " +
                         format_number(members.front().times[k]) +
                         ": the realisations of an ensemble must write their profiles at the same times");
  if (common < 3)
    throw InputError(paths[shortest] + ": " + std::to_string(common) +
                     " profile records; an ensemble needs at least 3 records common to every file");
  if (log && members[longest].records() > common)
    *log << "granseg: note: " << paths[longest] << " has " << members[longest].records() << " profile records, "
         << paths[shortest] << " only " << common << ": the ensemble uses the first " << common
         << " records of every file (t <= " << format_number(members.front().times[common - 1], 6) << ")\n";
  return common;
}

// Member m's field at record k on the first member's z grid (continuum coordinates).
std::vector<double> row_on(const BedData& member, const std::vector<double>& field, std::size_t k,
                           const std::vector<double>& z) {
  const std::size_t nb = member.bins();
  const std::vector<double> row(field.begin() + static_cast<std::ptrdiff_t>(k * nb),
                                field.begin() + static_cast<std::ptrdiff_t>((k + 1) * nb));
  std::vector<double> out;
  out.reserve(z.size());
  for (double zz : z) out.push_back(interpolate_clamped(member.z, row, zz));
  return out;
}

// A displacement grid's bin intervals in continuum coordinates. The DEM spans its displacement
// bins from the bottom to the settled top plus headroom with round(height / bin_width) bins, so
// two realisations' grids differ a little in spacing and often by a bin in count. Upper edges are
// the next bin's lower edge, computed alike, so that identical grids give identical intervals.
struct BinEdges {
  std::vector<double> lower, upper;
};
BinEdges bin_edges(const std::vector<double>& z, double z_offset) {
  const std::size_t n = z.size();
  const double width = n > 1 ? z[1] - z[0] : 0.0;
  BinEdges e;
  for (std::size_t i = 0; i < n; ++i) e.lower.push_back(z[i] - z_offset - 0.5 * width);
  for (std::size_t i = 0; i < n; ++i) e.upper.push_back(i + 1 < n ? e.lower[i + 1] : z[i] - z_offset + 0.5 * width);
  return e;
}

// The share of member bin [a, b] that lies in target bin j, the target's end bins open-ended (the
// DEM itself counts a start outside its bins in the nearest end bin). A bin without width (a grid
// of one bin) goes wholly where its centre lies.
double overlap_share(double a, double b, const BinEdges& target, std::size_t j) {
  const double inf = std::numeric_limits<double>::infinity();
  const double lo = j == 0 ? -inf : target.lower[j];
  const double hi = j + 1 == target.lower.size() ? inf : target.upper[j];
  if (!(b > a)) return a >= lo && a < hi ? 1.0 : 0.0;
  return std::max(0.0, std::min(b, hi) - std::max(a, lo)) / (b - a);
}

// The members' displacement sums of the ensemble's fit window added bin by bin on the first
// member's bins (continuum coordinates): each member bin's count and moments are split among the
// first's bins by the overlap of the intervals, as if its starts were spread evenly over the bin
// (identical grids: bin to bin). Every member has sums or none has (the same case writes the same
// records); lags must agree, and the bin spacings within 25 % (the same bin_width).
DiffusionProfile pooled_diffusion(const std::vector<std::string>& paths, const std::vector<BedData>& members,
                                  double fit_end_time) {
  std::vector<StoredDisplacementSums> sums;
  for (const auto& path : paths) sums.push_back(read_displacement_sums(path, fit_end_time));
  const StoredDisplacementSums& first = sums.front();
  const std::string where = "/observables/displacements";
  for (std::size_t m = 1; m < sums.size(); ++m)
    if (sums[m].empty() != first.empty())
      throw InputError((first.empty() ? paths[m] : paths.front()) + ": " + where + " holds sums written by t = " +
                       format_number(fit_end_time, 6) + ", but " + (first.empty() ? paths.front() : paths[m]) +
                       " holds none: the realisations do not sample the same displacements");
  if (first.empty()) return {};
  const std::size_t nz = first.z.size(), L = first.lag_time.size();
  const BinEdges target = bin_edges(first.z, members.front().z_offset);
  const double spacing = nz > 1 ? first.z[1] - first.z[0] : 0.0;
  StoredDisplacementSums pooled = first;
  for (std::size_t m = 1; m < sums.size(); ++m) {
    const StoredDisplacementSums& s = sums[m];
    bool same_lags = s.lag_time.size() == L;
    for (std::size_t l = 0; same_lags && l < L; ++l) same_lags = close_relative(s.lag_time[l], first.lag_time[l], 1e-9);
    if (!same_lags) throw InputError(paths[m] + ": " + where + "/lag_time differs from " + paths.front() + "'s");
    const std::size_t n = s.z.size();
    const double own_spacing = n > 1 ? s.z[1] - s.z[0] : 0.0;
    if (n > 1 && nz > 1 && std::abs(own_spacing - spacing) > 0.25 * spacing)
      throw InputError(paths[m] + ": " + where + "/z: bins " + format_number(own_spacing, 6) + " apart, " +
                       paths.front() + "'s " + format_number(spacing, 6) +
                       ": the realisations bin their displacements differently");
    const BinEdges own = bin_edges(s.z, members[m].z_offset);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < nz; ++j) {
        const double share = overlap_share(own.lower[i], own.upper[i], target, j);
        if (share == 0.0) continue;
        for (std::size_t k = 0; k < 2 * L; ++k) {  // species x lag
          pooled.count[k * nz + j] += share * s.count[k * n + i];
          pooled.sum_dz[k * nz + j] += share * s.sum_dz[k * n + i];
          pooled.sum_dz2[k * nz + j] += share * s.sum_dz2[k * n + i];
        }
      }
    pooled.records += s.records;
  }
  return diffusion_from_sums(pooled, members.front().z_offset);
}

}  // namespace

Json case_without_realisation_keys(const Json& resolved) {
  Json out = Json::object();
  if (resolved.contains("schema")) out["schema"] = resolved["schema"];
  if (!resolved.contains("dem")) return out;
  Json dem = resolved["dem"];
  if (dem.is_object()) {
    dem.erase("threads");
    if (dem.contains("output") && dem["output"].is_object()) {
      Json& output = dem["output"];
      output.erase("progress");
      for (const char* key : {"checkpoint", "lammps_dump"})
        if (output.contains(key) && output[key].is_object()) {
          output[key].erase("path");
          if (output[key].empty()) output.erase(key);  // a block that held only a path held nothing
        }
      if (output.empty()) dem.erase("output");
    }
  }
  out["dem"] = dem;
  return out;
}

void require_same_reduced_case(const std::vector<std::string>& paths, const std::vector<Json>& reduced,
                               const std::string& rule, const std::function<std::string(const std::string&)>& hint) {
  for (std::size_t m = 1; m < paths.size() && m < reduced.size(); ++m) {
    const Json patch = Json::diff(reduced.front(), reduced[m]);
    if (patch.empty()) continue;
    const std::string pointer = patch.front()["path"].get<std::string>();
    const Json::json_pointer at(pointer);
    const auto value = [&](const Json& doc) { return doc.contains(at) ? doc.at(at).dump() : std::string("(absent)"); };
    throw InputError(paths[m] + ": /parameters/case" + pointer + " = " + value(reduced[m]) + ", but " + paths.front() +
                     " has " + value(reduced.front()) + ": " + rule + (hint ? hint(pointer) : ""));
  }
}

BedData load_bed_ensemble(const std::vector<std::string>& paths, const BedScene& scene, double bed_threshold,
                          double fit_fraction, std::ostream* log) {
  if (paths.empty()) throw InputError("no DEM file given");
  if (paths.size() == 1) return load_bed_data(paths.front(), scene, bed_threshold, fit_fraction);

  std::vector<StoredDemCase> stored;
  for (const auto& path : paths) stored.push_back(read_stored_dem_case(path));
  require_same_case(paths, stored);
  std::vector<BedData> members;
  // Profiles only: the diffusion comes once, from the pooled sums of the common fit window.
  for (const auto& path : paths) members.push_back(load_bed_profiles(path, scene, bed_threshold));
  const std::size_t records = common_records(paths, members, log);

  // The first member's grid, bed edges and H: the averaged fields live on its z, and its H keeps
  // the closure's bed (H, z_offset_in_dem) the one those fields describe. A mean H would differ
  // by a fraction of a bin, below the profiles' resolution, and put the continuum's top cells
  // where the fields are only clamped.
  const BedData& first = members.front();
  BedData out;
  out.z_offset = first.z_offset;
  out.H = first.H;
  out.R = first.R;
  out.d_S = first.d_S;
  out.U = first.U;
  out.z = first.z;
  out.times.assign(first.times.begin(), first.times.begin() + static_cast<std::ptrdiff_t>(records));
  const std::size_t nb = out.bins();
  const double N = static_cast<double>(members.size());
  out.member_c.resize(members.size());
  for (auto field : {&BedData::c, &BedData::phi, &BedData::vx, &BedData::shear_rate, &BedData::T, &BedData::p,
                     &BedData::I, &BedData::omega_L, &BedData::omega_S}) {
    std::vector<double>& mean = out.*field;
    mean.assign((first.*field).begin(), (first.*field).begin() + static_cast<std::ptrdiff_t>(records * nb));
    // C_L is also kept member by member (for the comparison's realisation spread), from the same rows.
    const bool keep_members = field == &BedData::c;
    if (keep_members) out.member_c.front() = mean;
    for (std::size_t m = 1; m < members.size(); ++m)
      for (std::size_t k = 0; k < records; ++k) {
        const std::vector<double> row = row_on(members[m], members[m].*field, k, out.z);
        for (std::size_t j = 0; j < nb; ++j) mean[k * nb + j] += row[j];
        if (keep_members) out.member_c[m].insert(out.member_c[m].end(), row.begin(), row.end());
      }
    for (double& v : mean) v /= N;
  }

  const double fit_end = out.times.front() + fit_fraction * (out.times.back() - out.times.front());
  out.diffusion = pooled_diffusion(paths, members, fit_end);

  std::string hashes = "ensemble of " + std::to_string(members.size()) + ", records " + std::to_string(records) + ":";
  for (std::size_t m = 0; m < members.size(); ++m) {
    out.source += (m ? ", " : "") + paths[m];
    hashes += " " + members[m].data_hash;
    out.seeds.push_back(stored[m].seed);
  }
  out.data_hash = hash_text(hashes);
  return out;
}

}  // namespace granseg::calibration
