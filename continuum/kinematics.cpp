#include "continuum/kinematics.hpp"

#include "common/errors.hpp"

#include <gsl/gsl_interp.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace granseg::continuum {

namespace {

// A GSL interpolant over a validated table; Steffen (monotone) from 3 points, linear for 2.
class Spline {
 public:
  explicit Spline(const Table& table)
      : table_(table),
        interp_(gsl_interp_alloc(table.z.size() >= 3 ? gsl_interp_steffen : gsl_interp_linear, table.z.size()),
                gsl_interp_free),
        accel_(gsl_interp_accel_alloc(), gsl_interp_accel_free) {
    if (!interp_ || !accel_) throw RunError("gsl_interp_alloc: out of memory");
    if (gsl_interp_init(interp_.get(), table_.z.data(), table_.value.data(), table_.z.size()) != 0) {
      throw RunError("gsl_interp_init failed on a checked table");
    }
  }
  double value(double z) const {
    double y = 0.0;
    gsl_interp_eval_e(interp_.get(), table_.z.data(), table_.value.data(), clamp(z), accel_.get(), &y);
    return y;
  }
  double derivative(double z) const {
    double y = 0.0;
    gsl_interp_eval_deriv_e(interp_.get(), table_.z.data(), table_.value.data(), clamp(z), accel_.get(), &y);
    return y;
  }
  double integral(double a, double b) const {
    double y = 0.0;
    gsl_interp_eval_integ_e(interp_.get(), table_.z.data(), table_.value.data(), clamp(a), clamp(b), accel_.get(), &y);
    return y;
  }

 private:
  const Table& table_;
  std::unique_ptr<gsl_interp, void (*)(gsl_interp*)> interp_;
  std::unique_ptr<gsl_interp_accel, void (*)(gsl_interp_accel*)> accel_;
  double clamp(double z) const { return std::clamp(z, table_.z.front(), table_.z.back()); }
};

[[noreturn]] void missing(const char* field) {
  throw InputError(std::string("/continuum/kinematics/") + field +
                   ": required key is missing (an active term or field uses it)");
}

}  // namespace

std::vector<PointKinematics> evaluate_kinematics(const ContinuumCase& spec, const FieldNeeds& needs,
                                                 const std::vector<double>& z) {
  const auto& k = spec.kinematics;
  std::vector<PointKinematics> points(z.size());
  for (std::size_t i = 0; i < z.size(); ++i) points[i].z = z[i];

  if (needs.shear_rate || needs.shear_rate_gradient) {
    if (!k.shear_rate) missing("shear_rate");
    const auto& s = *k.shear_rate;
    if (s.kind == ShearRateSpec::Kind::exponential) {
      for (auto& p : points) {
        const double e = s.gamma0 * std::exp(-p.z / s.length);
        p.gdot = e + s.floor;
        p.dgdot_dz = -e / s.length;
      }
    } else {
      const Spline spline(s.table);
      for (auto& p : points) {
        p.gdot = std::max(0.0, spline.value(p.z));
        p.dgdot_dz = needs.shear_rate_gradient ? spline.derivative(p.z) : 0.0;
      }
    }
  }
  if (needs.temperature) {
    if (!k.temperature) missing("temperature");
    const auto& t = *k.temperature;
    if (t.kind == TemperatureSpec::Kind::power_of_shear) {
      for (auto& p : points) p.T = t.a * std::pow(p.gdot, t.n);
    } else {
      const Spline spline(t.table);
      for (auto& p : points) p.T = std::max(0.0, spline.value(p.z));
    }
  }
  if (needs.solid_fraction) {
    if (!k.solid_fraction) missing("solid_fraction");
    const auto& f = *k.solid_fraction;
    if (f.kind == SolidFractionSpec::Kind::constant) {
      for (auto& p : points) p.phi = f.value;
    } else {
      const Spline spline(f.table);
      for (auto& p : points) p.phi = spline.value(p.z);
    }
  }
  if (needs.pressure) {
    if (!k.pressure) missing("pressure");
    const auto& pr = *k.pressure;
    const double weight = pr.rho * pr.g;
    if (pr.kind == PressureSpec::Kind::table) {
      const Spline spline(pr.table);
      for (auto& p : points) p.p = std::max(0.0, spline.value(p.z));
    } else if (k.solid_fraction->kind == SolidFractionSpec::Kind::constant) {
      for (auto& p : points) p.p = pr.load + weight * k.solid_fraction->value * (spec.H - p.z);
    } else {
      const Spline phi(k.solid_fraction->table);
      for (auto& p : points) p.p = pr.load + weight * phi.integral(p.z, spec.H);
    }
    if (needs.solid_fraction) {
      for (auto& p : points) p.head = p.p / (p.phi * weight);
    }
  }
  if (needs.inertial_number) {
    // q must not depend on c (terms.hpp), so dbar is the bed's mean, fixed: d_mean, else the
    // mixture at c_mean; the DEM's I takes the local dbar (docs/closures.md).
    const double dbar = spec.d_mean.value_or(mixture_diameter(spec.d_S, spec.d_L(), spec.c_mean));
    for (auto& p : points) p.I = inertial_number(p.gdot, dbar, p.p, p.phi, k.pressure->rho);
  }
  return points;
}

}  // namespace granseg::continuum
