#include "common/provenance.hpp"

#include "git_stamp.hpp"

#include <gsl/gsl_version.h>
#include <hdf5.h>
#include <omp.h>
#include <Eigen/Core>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <sstream>

namespace granseg {

std::string program_version() { return GRANSEG_VERSION; }

std::string git_commit() { return std::string(GRANSEG_GIT_COMMIT) + (GRANSEG_GIT_DIRTY ? "-dirty" : ""); }

namespace {

std::string hdf5_version() {
  unsigned major = 0, minor = 0, release = 0;
  H5get_libversion(&major, &minor, &release);
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(release);
}

std::string utc_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

}  // namespace

nlohmann::json provenance_json() {
  nlohmann::json libraries = {
      {"sundials", GRANSEG_SUNDIALS_VERSION},
      {"hdf5", hdf5_version()},
      {"gsl", gsl_version},
      {"eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                    std::to_string(EIGEN_MINOR_VERSION)},
      {"nlohmann_json", std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." +
                            std::to_string(NLOHMANN_JSON_VERSION_MINOR) + "." +
                            std::to_string(NLOHMANN_JSON_VERSION_PATCH)},
      {"openmp", std::to_string(_OPENMP)}};
  return {{"program", "granseg"},         {"version", program_version()}, {"git_commit", git_commit()},
          {"compiler", GRANSEG_COMPILER}, {"libraries", libraries},       {"omp_max_threads", omp_get_max_threads()},
          {"date_utc", utc_now()}};
}

std::string version_report() {
  const nlohmann::json p = provenance_json();
  std::ostringstream out;
  out << "granseg " << p["version"].get<std::string>() << "\n"
      << "git commit: " << p["git_commit"].get<std::string>() << "\n"
      << "compiler: " << p["compiler"].get<std::string>() << "\n";
  for (const auto& [name, version] : p["libraries"].items()) {
    out << name << ": " << version.get<std::string>() << "\n";
  }
  return out.str();
}

std::string hash_text(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char ch : text) {
    h ^= ch;
    h *= 1099511628211ULL;
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

}  // namespace granseg
