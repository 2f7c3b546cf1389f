#include "calibration/frame_calibration.hpp"

#include "calibration/frame_bed.hpp"
#include "common/errors.hpp"
#include "common/linear_interpolation.hpp"
#include "common/provenance.hpp"
#include "continuum/closures.hpp"
#include "dem/coarse_grain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace granseg::calibration {

namespace {

using dem::CgField;

// The diffusion profile from the frames' displacements, and the two laws fitted to it.
void calibrate_frame_diffusion(const std::vector<dem::Frame>& frames, const FrameCalibrationSettings& s, double z_lo,
                               double z_hi, const std::vector<double>& gdot, const std::vector<double>& T,
                               const std::vector<double>& c_mean, FrameCalibration& out) {
  DiffusionSettings ds;
  ds.z_lo = z_lo;
  ds.z_hi = z_hi;
  ds.bins = s.diffusion_bins;
  ds.lags = s.lags;
  out.diffusion = measure_diffusion(frames, ds);
  std::vector<double> g_d, T_d, dbar_d, c_d;
  for (auto& zc : out.diffusion.z) {
    zc -= z_lo;
    g_d.push_back(interpolate_clamped_by_fraction(out.z, gdot.data(), zc));
    T_d.push_back(interpolate_clamped_by_fraction(out.z, T.data(), zc));
    const double cc = interpolate_clamped_by_fraction(out.z, c_mean.data(), zc);
    dbar_d.push_back(s.d_S * (cc * s.R + (1.0 - cc)));
    c_d.push_back(cc);
  }
  out.diffusion_laws = fit_diffusion_laws(out.diffusion, g_d, T_d, dbar_d, c_d, false);
}

// The closure file's content: the best local law by AIC, the preferred diffusion law, the
// kinematic tables, every fit, the data hash and the settings.
void fill_closure(const FrameCalibrationSettings& s, double H, std::size_t nf, double z_lo, double z_hi,
                  const std::string& data_hash, FrameCalibration& out) {
  ClosureContent& cl = out.closure;
  cl.d_S = s.d_S;
  cl.R = s.R;
  cl.H = H;
  const LocalLawFit* best = nullptr;
  for (const auto& l : out.local_laws)
    if (l.fit.identifiable && (!best || l.fit.aic < best->fit.aic)) best = &l;
  if (!best) best = &out.local_laws.front();
  cl.segregation_law = best->law;
  cl.segregation = best->fit;
  cl.diffusion_law = out.diffusion_laws.preferred.empty() ? "shear_rate" : out.diffusion_laws.preferred;
  cl.diffusion = out.diffusion_laws.of(cl.diffusion_law);
  cl.shear_rate = out.kinematics.shear_rate;
  cl.temperature = out.kinematics.temperature;
  cl.pressure = out.kinematics.pressure;
  cl.solid_fraction = out.kinematics.solid_fraction;
  for (auto& v : cl.solid_fraction.value) v = std::clamp(v, 1e-3, 1.0 - 1e-3);
  Json laws = Json::object();
  for (const auto& l : out.local_laws) {
    Json j = l.fit.to_json();
    j["delta_aic"] = std::isfinite(l.delta_aic) ? Json(l.delta_aic) : Json(nullptr);
    laws[l.law] = j;
  }
  cl.fits = {{"velocity", out.kinematics.velocity.to_json()},
             {"velocity_with_floor", out.kinematics.velocity_floor.to_json()},
             {"temperature_law", out.kinematics.temperature_law.to_json()},
             {"local_segregation", laws}};
  cl.fits.update(out.diffusion_laws.to_json());
  cl.data_hash = data_hash;
  cl.settings = {{"R", s.R},
                 {"d_S", s.d_S},
                 {"bin_width", s.bin_width},
                 {"kernel_width", s.kernel_width},
                 {"diffusion_bins", s.diffusion_bins},
                 {"lags", s.lags},
                 {"density", s.density},
                 {"gravity", s.gravity},
                 {"c_margin", s.c_margin},
                 {"frames", nf},
                 {"z_bottom", z_lo},
                 {"z_top", z_hi}};
}

}  // namespace

FrameCalibration calibrate_frames(const std::vector<dem::Frame>& frames, const FrameCalibrationSettings& s) {
  if (frames.size() < 2) throw InputError("calibration: need at least 2 frames, got " + std::to_string(frames.size()));
  const dem::CellGeometry& cell = frames.front().cell;
  const double z_lo = cell.z_bottom, z_hi = cell.z_top;
  if (!(z_hi > z_lo)) throw InputError("calibration: the cell has no height (z_top <= z_bottom)");
  const double H = z_hi - z_lo;
  const dem::CgGrid grid = dem::CgGrid::with_spacing(z_lo, z_hi, s.bin_width);
  dem::CgSettings cg;
  cg.width = s.kernel_width;
  dem::CgFieldSet fields;
  for (CgField f :
       {CgField::c, CgField::phi, CgField::rho, CgField::vx, CgField::T, CgField::omega_L, CgField::omega_S})
    fields.set(static_cast<std::size_t>(f));

  const std::size_t nb = grid.bins, nf = frames.size();
  std::vector<std::vector<double>> c(nf), phi(nf), om_L(nf), om_S(nf);
  std::vector<double> vx(nb, 0.0), T(nb, 0.0), rho(nb, 0.0), phi_mean(nb, 0.0), c_mean(nb, 0.0);
  std::ostringstream data;  // what the hash covers
  data.precision(17);
  double flowing_mass = 0.0;
  for (std::size_t i = 0; i < frames.front().size(); ++i)
    if (frames.front().species[i] != dem::Species::wall) flowing_mass += frames.front().mass[i];
  if (!(flowing_mass > 0)) throw InputError("calibration: the frames hold no flowing particles");
  for (std::size_t k = 0; k < nf; ++k) {
    const dem::CgProfile p = dem::coarse_grain_profile(frames[k], dem::CgAxis::z, grid, cg, fields);
    c[k] = p[CgField::c];
    phi[k] = p[CgField::phi];
    om_L[k] = p[CgField::omega_L];
    om_S[k] = p[CgField::omega_S];
    for (std::size_t b = 0; b < nb; ++b) {
      vx[b] += p[CgField::vx][b] / nf;
      T[b] += p[CgField::T][b] / nf;
      rho[b] += p[CgField::rho][b] / nf;
      phi_mean[b] += phi[k][b] / nf;
      c_mean[b] += c[k][b] / nf;
      data << frames[k].time << ' ' << c[k][b] << ' ' << p[CgField::vx][b] << ' ' << om_L[k][b] << '\n';
    }
  }

  FrameCalibration out;
  for (std::size_t b = 0; b < nb; ++b) out.z.push_back(grid.centre(b) - z_lo);
  out.c_mean = c_mean;
  // Hydrostatic pressure: the top presses with the flowing weight (the seed paper's load), plus
  // the weight of the material above; a dump has no contact forces to measure it from.
  const std::vector<double> p =
      hydrostatic_pressure(rho, grid.spacing(), s.gravity, top_load(frames.front(), s.gravity));
  // The kinematic fits use the bins where the kernel sees bulk material only: within a kernel
  // width of the lowest or highest flowing particle the coarse-grained fields are averages over
  // a truncated kernel. The tables
  // are carried to z = 0 and z = H with their end values, as the continuum needs [0, H].
  double lowest = std::numeric_limits<double>::infinity(), highest = -lowest;
  for (const auto& fr : frames)
    for (std::size_t i = 0; i < fr.size(); ++i)
      if (fr.species[i] != dem::Species::wall) {
        lowest = std::min(lowest, fr.z[i]);
        highest = std::max(highest, fr.z[i]);
      }
  KinematicProfiles kp;
  for (std::size_t b = 0; b < nb; ++b) {
    const double zc = grid.centre(b);
    if (zc < lowest + s.kernel_width || zc > highest - s.kernel_width) continue;
    kp.z.push_back(out.z[b]);
    kp.vx.push_back(vx[b]);
    kp.T.push_back(T[b]);
    kp.p.push_back(p[b]);
    kp.phi.push_back(phi_mean[b]);
  }
  if (kp.z.size() < 4) throw InputError("calibration: fewer than 4 bins hold bulk material");
  out.kinematics = fit_kinematics(kp);
  for (Table1D* t : {&out.kinematics.shear_rate, &out.kinematics.temperature, &out.kinematics.pressure,
                     &out.kinematics.solid_fraction}) {
    if (t->z.empty()) continue;
    if (t->z.front() > 0.0) {
      t->z.insert(t->z.begin(), 0.0);
      t->value.insert(t->value.begin(), t->value.front());
    }
    if (t->z.back() < H) {
      t->z.push_back(H);
      t->value.push_back(t->value.back());
    }
  }
  std::vector<double> gdot(nb);
  for (std::size_t b = 0; b < nb; ++b)
    gdot[b] =
        interpolate_clamped_by_fraction(out.kinematics.shear_rate.z, out.kinematics.shear_rate.value.data(), out.z[b]);
  const std::vector<double> dgdot = smoothed_derivative(out.z, gdot, 2);

  // The inertial-number term's I with the bed's mean diameter, as the continuum takes it.
  double bed_c = 0.0;
  for (double v : c_mean) bed_c += v / static_cast<double>(nb);
  const double bed_dbar = continuum::mixture_diameter(s.d_S, s.d_S * s.R, bed_c);
  std::vector<SegregationSample> samples;
  for (std::size_t k = 0; k < nf; ++k)
    for (std::size_t b = 0; b < nb; ++b) {
      if (c[k][b] < s.c_margin || c[k][b] > 1.0 - s.c_margin || phi[k][b] < 0.3) continue;
      SegregationSample smp;
      smp.state.c = c[k][b];
      smp.state.kinematics.gdot = gdot[b];
      smp.state.kinematics.dgdot_dz = dgdot[b];
      smp.state.kinematics.T = T[b];
      smp.state.kinematics.head = p[b] / (phi_mean[b] * s.density * s.gravity);
      smp.state.kinematics.p = p[b];
      smp.state.kinematics.phi = phi_mean[b];
      smp.state.kinematics.I = continuum::inertial_number(gdot[b], bed_dbar, p[b], phi_mean[b], s.density);
      smp.omega_L = om_L[k][b];
      smp.omega_S = om_S[k][b];
      samples.push_back(smp);
    }
  out.local_laws = fit_local_laws(samples, s.d_S, s.R);

  calibrate_frame_diffusion(frames, s, z_lo, z_hi, gdot, T, c_mean, out);
  fill_closure(s, H, nf, z_lo, z_hi, hash_text(data.str()), out);
  return out;
}

}  // namespace granseg::calibration
