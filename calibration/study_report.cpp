#include "calibration/study_report.hpp"

#include "common/atomic_output.hpp"
#include "common/h5file.hpp"
#include "common/output_stamp.hpp"
#include "common/provenance.hpp"

#include <cmath>
#include <sstream>

namespace granseg::calibration {

namespace {

std::string number(double x, int digits = 3) { return std::isfinite(x) ? format_number(x, digits) : "-"; }

std::string paper_value(const PaperFeature& f) {
  std::string v;
  if (f.paper_lo < 0.0)
    v = "-";
  else if (f.paper_lo == f.paper_hi)
    v = "about " + number(f.paper_lo);
  else
    v = number(f.paper_lo) + " to " + number(f.paper_hi);
  if (f.paper_z >= 0.0) v += " at " + number(f.paper_z) + " d";
  return v;
}

// Whether every readable feature of a mixture lies within the tolerances, and how many are readable.
std::pair<bool, std::size_t> all_within(const MixturePrediction& p) {
  bool ok = true;
  std::size_t readable = 0;
  for (const auto& m : p.features) {
    if (!m.readable) continue;
    ++readable;
    ok = ok && m.value_within && m.position_within;
  }
  return {ok && readable > 0, readable};
}

Json settings_json(const StudySettings& s) {
  return Json{{"calibration_shear", s.calibration_shear},
              {"stiffness", s.stiffness > 0.0 ? Json(s.stiffness) : Json("the case's own")},
              {"prediction_shear", s.prediction_shear},
              {"feature_value_tolerance", feature_value_tolerance},
              {"feature_position_tolerance", feature_position_tolerance}};
}

void mixture_section(std::ostringstream& md, const MixturePrediction& p) {
  const StudyMixture& m = p.mixture;
  md << "\n## " << m.name << " (R = " << number(m.size_ratio) << ", M = " << number(m.mass_ratio) << ")\n\n"
     << "Preferred law of the calibration: " << p.preferred << "; the prediction is the average of " << p.members.size()
     << " identifiable laws";
  for (std::size_t k = 0; k < p.members.size(); ++k) md << (k ? ", " : " (") << p.members[k];
  md << (p.members.empty() ? "" : ")") << ". Steady SI " << number(p.SI) << " +- " << number(p.SI_band)
     << ", dx_95 from the inverse start " << number(p.dx95, 4) << " d.\n\n"
     << "| statement | read as | paper | predicted | band +- | miss | within |\n|---|---|---|---|---|---|---|\n";
  for (const MeasuredFeature& f : p.features) {
    md << "| " << f.row->name << " | " << describe_feature(*f.row) << " | " << paper_value(*f.row) << " | ";
    if (!f.readable) {
      md << "not in this bed | - | - | - |\n";
      continue;
    }
    md << number(f.value);
    if (f.row->paper_z >= 0.0) md << " at " << number(f.z) << " d";
    md << " | " << number(f.half_width) << " | " << (f.row->paper_lo < 0.0 ? "-" : number(f.miss)) << " | "
       << (f.value_within && f.position_within ? "yes" : "no") << " |\n";
  }
  md << "\nWhat the study changed in the case: ";
  for (std::size_t k = 0; k < m.substitutions.size(); ++k) md << (k ? "; " : "") << "`" << m.substitutions[k] << "`";
  md << ".\n";
}

// The joint fit: each model's parameters, fit and held-out scores, then the transfers.
void joint_section(std::ostringstream& md, const StudyJoint& joint) {
  md << "\n## The joint fit across mixtures\n\n";
  if (!joint.skipped.empty()) {
    md << "Not run: " << joint.skipped << "\n";
    return;
  }
  md << "Law pooled: " << joint.law
     << ". Each model fits every mixture's C_L(z, t) over its fit window at once; the held-out RMS leaves "
        "one mixture out, refits, and predicts it. The errors treat every residual as independent and are far "
        "too small; a fit stopped a few of them short is scored where it stopped (docs/study.md, \"Limits\").\n\n"
     << "| model | formula | parameters | RMS | delta AIC | held-out RMS (mixtures) | fit |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const JointFit& f : joint.models) {
    md << "| " << joint_model_name(f.model) << " | " << joint_model_formula(f.model) << " | ";
    for (std::size_t k = 0; k < f.fit.parameters.size(); ++k)
      md << (k ? ", " : "") << f.fit.parameters[k].name << " = " << number(f.fit.parameters[k].value) << " +- "
         << number(f.fit.parameters[k].standard_error, 2);
    md << " | " << number(f.rms) << " | " << number(f.delta_aic) << " | "
       << (f.held_out_count > 0 ? number(f.held_out_rms) : std::string("-")) << " (" << f.held_out_count << ") | "
       << (f.fit.identifiable ? std::string("converged") : f.fit.reason) << " |\n";
  }
  if (joint.transfers.empty()) return;
  md << "\nTransfer: fitted on the mixtures at one R alone, predicted at the other.\n\n"
     << "| model | trained on | predicted | RMS |\n|---|---|---|---|\n";
  for (const JointTransfer& t : joint.transfers) {
    md << "| " << joint_model_name(t.model) << " | ";
    for (std::size_t k = 0; k < t.train.size(); ++k) md << (k ? ", " : "") << t.train[k];
    md << " | " << t.count << " of " << t.predictions.size() << " | ";
    if (t.count > 0)
      md << number(t.rms);
    else if (!t.predictions.empty())
      md << "- (" << t.predictions.front().reason << ")";
    md << " |\n";
  }
}

// The side-wall enrichment of small grains, mixture by mixture.
void horizontal_section(std::ostringstream& md, const std::vector<MixturePrediction>& predictions) {
  md << "\n## Horizontal segregation in the calibration runs\n\n"
     << "C_S in the " << number(YzBaselineSettings{}.wall_band)
     << " d next to each side wall minus C_S inside, on the window's mean map minus the start's (the packing's "
        "own layering at a flat wall is not segregation). Positive: small grains at the walls, as the paper "
        "reports. Error: block averages over the window.\n\n"
     << "| mixture | enrichment | window | start | snapshots |\n|---|---|---|---|---|\n";
  for (const MixturePrediction& p : predictions) {
    const MixtureHorizontal& h = p.horizontal;
    md << "| " << p.mixture.name << " | ";
    if (!h.measured) {
      md << "not measured: " << h.reason << " | - | - | " << h.snapshots << " |\n";
      continue;
    }
    md << number(h.wall.enrichment) << " +- " << number(h.wall.error, 2) << " | " << number(h.wall.window) << " +- "
       << number(h.wall.window_error, 2) << " | " << number(h.wall.baseline) << " +- "
       << number(h.wall.baseline_error, 2) << " | " << h.snapshots << " |\n";
  }
}

// /study/yz/<mixture>: the map's bin centres, the maps, the enrichment and the settings.
void write_yz_group(H5File& file, const std::string& g, const MixtureHorizontal& h) {
  file.create_group(g);
  const YzMapDifference& m = h.map;
  file.write(g + "/y", m.y.centres());
  file.write(g + "/z", m.z.centres());
  const std::vector<std::size_t> dims = {m.y.bins, m.z.bins};
  file.write(g + "/baseline", m.baseline, dims);
  file.write(g + "/window", m.window, dims);
  file.write(g + "/difference", m.difference, dims);
  file.write(g + "/difference_error", m.difference_error, dims);
  file.create_group(g + "/wall_enrichment");
  const std::pair<const char*, double> wall[] = {
      {"enrichment", h.wall.enrichment},     {"error", h.wall.error},       {"window", h.wall.window},
      {"window_error", h.wall.window_error}, {"baseline", h.wall.baseline}, {"baseline_error", h.wall.baseline_error}};
  for (const auto& [name, value] : wall)
    if (std::isfinite(value)) file.write_scalar(g + "/wall_enrichment/" + name, value);
  const std::pair<const char*, double> settings[] = {{"baseline_records", double(h.settings.baseline_records)},
                                                     {"window_first", double(h.settings.window_first)},
                                                     {"blocks", double(h.settings.blocks)},
                                                     {"wall_band", h.settings.wall_band},
                                                     {"kernel_width", study_map_kernel_width},
                                                     {"bin_width", study_map_bin}};
  for (const auto& [name, value] : settings) file.write_scalar(g + "/" + name, value);
}

}  // namespace

std::vector<std::string> study_plots(const StudyOutcome& outcome) {
  std::vector<std::string> plots = {"study_steady.png", "study_cl_maps.png", "study_si.png", "study_com.png"};
  for (const MixturePrediction& p : outcome.predictions)
    if (p.horizontal.measured) {
      plots.push_back("study_yz.png");
      break;
    }
  return plots;
}

std::string study_markdown(const StudyOutcome& outcome, const std::vector<std::string>& plots) {
  const auto& predictions = outcome.predictions;
  const auto& trends = outcome.trends;
  const StudySettings& settings = outcome.settings;
  std::ostringstream md;
  md << "# Study: the seed paper's mixtures predicted from short DEM runs\n\n"
     << "Each mixture was calibrated on " << number(settings.calibration_shear, 6)
     << " d of shear from a mixed start; its steady profile and its transient from the paper's inverse start to "
     << number(settings.prediction_shear, 6)
     << " d come from the average of its identifiable candidate laws. The band (2 sigma) holds the parameter "
        "covariance and the spread between the laws; no run here reaches steady state in this cell, so the "
        "kinematic drift is not in it. A statement counts as reproduced within "
     << number(feature_value_tolerance) << " of the paper's value or range, and a position within "
     << number(feature_position_tolerance) << " d. Nothing is fitted to the paper's numbers.\n\n";
  std::size_t reproduced = 0;
  md << "| mixture | R | M | steady SI | dx_95 (d) | statements within | all within |\n|---|---|---|---|---|---|---|\n";
  for (const MixturePrediction& p : predictions) {
    std::size_t within = 0;
    for (const auto& f : p.features) within += f.readable && f.value_within && f.position_within;
    const auto [ok, readable] = all_within(p);
    reproduced += ok;
    md << "| " << p.mixture.name << " | " << number(p.mixture.size_ratio) << " | " << number(p.mixture.mass_ratio)
       << " | " << number(p.SI) << " +- " << number(p.SI_band) << " | " << number(p.dx95, 4) << " | " << within
       << " of " << readable << " | " << (ok ? "yes" : "no") << " |\n";
  }
  md << "\nMixtures with every statement reproduced: " << reproduced << " of " << predictions.size() << ".\n\n"
     << "## The paper's trends\n\nHigher M and R segregate faster (smaller dx_95) and reach a higher SI.\n\n"
     << "| quantity | lower M or R | higher M or R | values | as the paper |\n|---|---|---|---|---|\n";
  for (const TrendCheck& t : trends)
    md << "| " << t.quantity << " | " << t.lower << " | " << t.higher << " | " << number(t.lower_value, 4) << " -> "
       << number(t.higher_value, 4) << " | " << (t.as_paper ? "yes" : "no") << " |\n";
  if (trends.empty()) md << "| (no two mixtures differ in one ratio only) | | | | |\n";
  joint_section(md, outcome.joint);
  horizontal_section(md, predictions);
  if (!plots.empty()) md << "\n## Figures\n\n";
  for (const std::string& plot : plots) md << "![" << plot << "](" << plot << ")\n\n";
  for (const MixturePrediction& p : predictions) mixture_section(md, p);
  return md.str();
}

Json study_json(const StudyOutcome& outcome) {
  const auto& predictions = outcome.predictions;
  Json out{{"provenance", provenance_json()}, {"settings", settings_json(outcome.settings)}};
  Json mixtures = Json::array();
  for (const MixturePrediction& p : predictions) {
    Json features = Json::array();
    for (const MeasuredFeature& f : p.features) {
      Json j{{"name", f.row->name}, {"read_as", describe_feature(*f.row)}, {"readable", f.readable}};
      if (f.readable)
        j.update({{"value", f.value},
                  {"z", f.z},
                  {"band_half_width", f.half_width},
                  {"miss", f.row->paper_lo < 0.0 ? Json(nullptr) : Json(f.miss)},
                  {"within", f.value_within && f.position_within}});
      features.push_back(j);
    }
    mixtures.push_back({{"name", p.mixture.name},
                        {"record", study_record(p.mixture)},
                        {"preferred_law", p.preferred},
                        {"averaged_laws", p.members},
                        {"SI", p.SI},
                        {"SI_band", p.SI_band},
                        {"dx95", finite_or_null(p.dx95)},
                        {"features", features}});
    if (p.horizontal.measured)
      out["wall_enrichment"][p.mixture.name] = p.horizontal.wall.to_json();
    else
      out["wall_enrichment"][p.mixture.name] = {{"measured", false}, {"reason", p.horizontal.reason}};
  }
  out["mixtures"] = mixtures;
  out["joint"] = outcome.joint.to_json();
  Json t = Json::array();
  for (const TrendCheck& c : outcome.trends)
    t.push_back({{"quantity", c.quantity},
                 {"lower", c.lower},
                 {"higher", c.higher},
                 {"lower_value", finite_or_null(c.lower_value)},
                 {"higher_value", finite_or_null(c.higher_value)},
                 {"as_paper", c.as_paper}});
  out["trends"] = t;
  return out;
}

void write_study_h5(const std::string& path, const StudyOutcome& outcome) {
  const auto& predictions = outcome.predictions;
  Json resolved{{"study", settings_json(outcome.settings)}, {"mixtures", Json::array()}};
  for (const MixturePrediction& p : predictions) resolved["mixtures"].push_back(p.mixture.calibration_case);
  AtomicOutput out(path);
  {
    H5File file = H5File::create(out.temporary().string());
    write_output_stamp(file, resolved, std::nullopt);
    for (const MixturePrediction& p : predictions) {
      const std::string g = "/study/" + p.mixture.name;
      file.create_group(g);
      const std::pair<const char*, const std::vector<double>*> series[] = {
          {"z", &p.z},          {"c", &p.c},         {"band", &p.band},  {"dx", &p.dx},
          {"SI", &p.SI_series}, {"COM_L", &p.COM_L}, {"COM_S", &p.COM_S}};
      for (const auto& [name, values] : series) file.write(g + "/" + name, *values);
      file.write(g + "/cl_map", p.cl_map, {p.dx.size(), p.z.size()});
      const std::pair<const char*, double> scalars[] = {{"SI_steady", p.SI},
                                                        {"SI_band", p.SI_band},
                                                        {"dx95", p.dx95},
                                                        {"size_ratio", p.mixture.size_ratio},
                                                        {"mass_ratio", p.mixture.mass_ratio}};
      // dx95 is left out where the transient never reaches 95 % of the way: no NaN is written.
      for (const auto& [name, value] : scalars)
        if (std::isfinite(value)) file.write_scalar(g + "/" + name, value);
      if (p.horizontal.measured) write_yz_group(file, "/study/yz/" + p.mixture.name, p.horizontal);
    }
  }
  out.commit();
}

}  // namespace granseg::calibration
