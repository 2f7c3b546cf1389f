#include "calibration/start_pooling.hpp"

#include "calibration/bed_ensemble.hpp"
#include "calibration/segregation_laws.hpp"
#include "common/errors.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace granseg::calibration {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// The laws every start holds as a candidate, in the first start's order.
std::vector<std::string> common_laws(const std::vector<CalibratedMixture>& starts) {
  std::vector<std::string> laws;
  for (const auto& c : starts.front().cal->candidates)
    if (std::all_of(starts.begin(), starts.end(), [&](const auto& s) { return s.cal->candidate(c.name); }))
      laws.push_back(c.name);
  return laws;
}

void pool_law(const std::vector<CalibratedMixture>& starts, PooledLaw& out, const JointFitSettings& settings) {
  std::vector<JointMixture> mixtures;
  for (const auto& s : starts) mixtures.push_back(joint_mixture(s.name, out.law, *s.bed, *s.cal, *s.scene));
  // The own fits' residuals must be the joint fit's, start by start, for the AICs to compare.
  double separate_rss = 0.0;
  std::size_t separate_n = 0, separate_p = 0;
  for (std::size_t j = 0; j < starts.size(); ++j) {
    const FitResult& own = starts[j].cal->candidate(out.law)->fit;
    const std::size_t n = (mixtures[j].window_records() - 1) * mixtures[j].observed.bins();
    if (own.n != n || !std::isfinite(own.rss)) {
      out.skipped = "start '" + starts[j].name + "' has no own fit of this law over its window to compare with";
      return;
    }
    out.own_rms.push_back(std::sqrt(own.rss / static_cast<double>(n)));
    separate_rss += own.rss;
    separate_n += n;
    separate_p += own.size();
  }
  out.joint = fit_joint(mixtures, JointModel::S_per_R, settings);
  if (!joint_fit_usable(out.joint.fit)) {
    out.skipped = "the pooled fit is not identifiable: " + out.joint.fit.reason;
    return;
  }
  const double N = static_cast<double>(separate_n);
  out.separate_aic = N * std::log(separate_rss / N) + 2.0 * static_cast<double>(separate_p);
  out.delta_aic = out.joint.fit.aic - out.separate_aic;
  out.held_out_rms.assign(starts.size(), nan);
  for (const auto& h : out.joint.held_out)
    for (std::size_t j = 0; j < starts.size(); ++j)
      if (h.mixture == starts[j].name && h.predicted) out.held_out_rms[j] = h.rms;
  const FitResult& a = starts[0].cal->candidate(out.law)->fit;
  const FitResult& b = starts[1].cal->candidate(out.law)->fit;
  for (std::size_t k = 0; k < a.size() && k < b.size(); ++k) {
    const double e = std::hypot(a.parameters[k].standard_error, b.parameters[k].standard_error);
    out.difference_errors.push_back(std::abs(a.parameters[k].value - b.parameters[k].value) / e);
  }
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

std::string make_verdict(const StartPooling& p) {
  const PooledLaw& law = p.preferred_law();
  const bool same_own = std::all_of(p.own_preferred.begin(), p.own_preferred.end(),
                                    [&](const std::string& s) { return s == p.preferred; });
  std::string v = "pooled law " + p.preferred +
                  (law.joint.fit.identifiable ? std::string() : " (no pooled fit identifiable; it stopped short)") +
                  " (starts' own choices: " + join(p.own_preferred) + "); ";
  v += "delta AIC of one law over one fit per start " + format_number(law.delta_aic, 4);
  if (p.agree) return v + ": the starts agree on one law";
  const bool own_agree = std::all_of(p.own_preferred.begin(), p.own_preferred.end(),
                                     [&](const std::string& s) { return s == p.own_preferred.front(); });
  const std::string why = same_own    ? "they want different values of it"
                          : own_agree ? "each prefers " + p.own_preferred.front() + " on its own, but not pooled"
                                      : "they prefer different laws";
  return v + ": the starts do not agree (" + why + ")";
}

Json finite_or_null(double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); }

}  // namespace

void require_starts_of_one_case(const std::vector<std::string>& paths, const std::vector<Json>& resolved) {
  const auto reduced = [](const Json& r) {
    Json out = case_without_realisation_keys(r);
    if (!out.contains("dem") || !out["dem"].is_object()) return out;
    Json& dem = out["dem"];
    // How long each start ran and what it wrote when do not move a particle up to its end: an
    // inverse start runs longer to reach steady state. Each start is calibrated on its own window.
    dem.erase("run");
    dem.erase("output");
    if (dem.contains("mixture") && dem["mixture"].is_object()) dem["mixture"].erase("start");
    return out;
  };
  std::vector<Json> scenes;
  for (const auto& r : resolved) scenes.push_back(reduced(r));
  require_same_reduced_case(
      paths, scenes, "pooled starts must be one scene but for the seed, the start, the run length and the outputs");
}

const PooledLaw& StartPooling::preferred_law() const {
  for (const auto& l : laws)
    if (l.law == preferred) return l;
  throw RunError("start pooling: no pooled law named '" + preferred + "'");
}

StartPooling pool_starts(const std::vector<CalibratedMixture>& starts, const JointFitSettings& settings) {
  if (starts.size() < 2)
    throw InputError("pooling starts: needs at least 2 starts of one mixture, got " + std::to_string(starts.size()));
  const CalibratedMixture& first = starts.front();
  for (const auto& s : starts) {
    if (!same_ratio(s.bed->R, first.bed->R))
      throw InputError("pooling starts: '" + s.name + "' has R = " + format_number(s.bed->R) + ", but '" + first.name +
                       "' has R = " + format_number(first.bed->R) + ": the starts must be of one mixture");
    if (!same_ratio(s.scene->mixture.mass_ratio, first.scene->mixture.mass_ratio))
      throw InputError("pooling starts: '" + s.name + "' has mass ratio " + format_number(s.scene->mixture.mass_ratio) +
                       ", but '" + first.name + "' has " + format_number(first.scene->mixture.mass_ratio) +
                       ": the starts must be of one mixture");
    const std::string differs = geometry_difference(mixture_geometry(*first.scene), mixture_geometry(*s.scene));
    if (!differs.empty())
      throw InputError("pooling starts: '" + s.name + "' and '" + first.name + "' are different scenes (" + differs +
                       ")");
  }
  StartPooling out;
  for (const auto& s : starts) {
    out.starts.push_back(s.name);
    out.own_preferred.push_back(s.cal->preferred);
  }
  for (const std::string& law : common_laws(starts)) {
    PooledLaw pooled;
    pooled.law = law;
    try {
      pool_law(starts, pooled, settings);
    } catch (const std::runtime_error& e) {  // a pooling check (InputError) or a failed run (RunError)
      pooled.skipped = e.what();
    }
    out.laws.push_back(std::move(pooled));
  }
  // As each start's own selection: the smallest AIC among the identifiable fits. Only when none
  // is identifiable, among those that stopped short of their optimum (joint_fit_usable).
  for (const bool identifiable_only : {true, false}) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& l : out.laws)
      if (l.pooled() && (l.joint.fit.identifiable || !identifiable_only) && l.joint.fit.aic < best) {
        best = l.joint.fit.aic;
        out.preferred = l.law;
      }
    if (!out.preferred.empty()) break;
  }
  if (out.preferred.empty()) {
    std::string reasons;
    for (const auto& l : out.laws) reasons += "; " + l.law + ": " + l.skipped;
    throw RunError("pooling starts: no law could be fitted to every start" +
                   (reasons.empty() ? std::string(" (the starts share no candidate law)") : reasons));
  }
  const bool same_own = std::all_of(out.own_preferred.begin(), out.own_preferred.end(),
                                    [&](const std::string& s) { return s == out.preferred; });
  out.agree = same_own && out.preferred_law().delta_aic <= 0.0;
  out.verdict = make_verdict(out);
  return out;
}

Json StartPooling::to_json() const {
  Json laws_json = Json::object();
  for (const auto& l : laws) {
    Json entry = {{"pooled", l.pooled()}};
    if (!l.pooled()) {
      entry["reason"] = l.skipped;
      laws_json[l.law] = entry;
      continue;
    }
    entry["fit"] = l.joint.fit.to_json();
    entry["separate_aic"] = finite_or_null(l.separate_aic);
    entry["delta_aic"] = finite_or_null(l.delta_aic);
    Json per_start = Json::array();
    for (std::size_t j = 0; j < starts.size(); ++j)
      per_start.push_back(
          {{"name", starts[j]},
           {"own_rms", finite_or_null(l.own_rms[j])},
           {"pooled_rms", finite_or_null(j < l.joint.mixture_rms.size() ? l.joint.mixture_rms[j] : nan)},
           {"held_out_rms", finite_or_null(l.held_out_rms[j])}});
    entry["starts"] = per_start;
    Json differences = Json::array();
    for (double d : l.difference_errors) differences.push_back(finite_or_null(d));
    entry["difference_in_errors"] = differences;
    laws_json[l.law] = entry;
  }
  return {{"starts", starts},       {"own_preferred", own_preferred},
          {"preferred", preferred}, {"agree", agree},
          {"verdict", verdict},     {"laws", laws_json}};
}

Calibration pooled_calibration(const StartPooling& pooling, const Calibration& first) {
  Calibration out = first;
  out.candidates.clear();
  for (const Candidate& own : first.candidates) {
    const auto it = std::find_if(pooling.laws.begin(), pooling.laws.end(),
                                 [&](const PooledLaw& l) { return l.law == own.name && l.pooled(); });
    if (it == pooling.laws.end()) continue;
    const SegregationLaw& law = find_segregation_law(own.name, "pooled law");
    Candidate cand = own;
    cand.fit = it->joint.fit;
    cand.fit.parameters.front().name = law.parameters.front().name;  // "S(R=1.5)" is the law's S
    cand.values = it->joint.mixture_values.front();
    cand.spec = law.continuum_case(own.spec, cand.values);
    out.candidates.push_back(std::move(cand));
  }
  out.preferred = pooling.preferred;
  return out;
}

}  // namespace granseg::calibration
