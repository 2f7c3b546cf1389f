#include "calibration/lammps_dump_reader.hpp"

#include "common/errors.hpp"

#include <glob.h>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

namespace granseg::calibration {

namespace {

std::vector<std::string> split_words(const std::string& line) {
  std::vector<std::string> words;
  std::istringstream in(line);
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

dem::Species role_of(const std::string& name, const std::string& where) {
  if (name == "small") return dem::Species::small;
  if (name == "large") return dem::Species::large;
  if (name == "wall") return dem::Species::wall;
  throw_unknown_name(where, "particle role", name, {"small", "large", "wall"});
}

void add_type(TypeMap& map, long type, dem::Species role, const std::string& where) {
  if (type < 1) throw InputError(where + ": LAMMPS atom types are integers >= 1, got " + std::to_string(type));
  const auto [it, inserted] = map.species.emplace(type, role);
  if (!inserted && it->second != role)
    throw InputError(where + ": atom type " + std::to_string(type) + " is given two roles");
}

// Reads one dump file line by line; knows where it is for every message.
class DumpParser {
 public:
  DumpParser(const std::string& path, const DumpReadOptions& options) : path_(path), options_(options), in_(path) {
    if (!in_) throw InputError(path + ": cannot open LAMMPS dump file");
    std::error_code error;
    file_size_ = std::filesystem::file_size(path, error);
    if (error) throw InputError(path + ": cannot read the size of the LAMMPS dump file (" + error.message() + ")");
  }

  std::vector<dem::Frame> read_all() {
    std::vector<dem::Frame> frames;
    std::string item;
    while (next_item(item, /*eof_ok=*/true)) {
      frames.push_back(read_step(item));
      if (frames.size() > 1 && frames.back().step <= frames[frames.size() - 2].step)
        fail(step_line_, "timestep " + std::to_string(frames.back().step) + " does not follow timestep " +
                             std::to_string(frames[frames.size() - 2].step) + " (steps must increase)");
    }
    if (frames.empty()) throw InputError(path_ + ": no timestep found (not a LAMMPS dump file?)");
    return frames;
  }

 private:
  std::string path_;
  const DumpReadOptions& options_;
  std::ifstream in_;
  std::uintmax_t file_size_ = 0;
  long line_no_ = 0;
  long step_line_ = 0;
  std::string line_;

  [[noreturn]] void fail(long line, const std::string& what) const {
    throw InputError(path_ + ":" + std::to_string(line) + ": " + what);
  }

  bool read_line() {
    if (!std::getline(in_, line_)) return false;
    ++line_no_;
    return true;
  }

  // Advances to the next "ITEM: ..." line, skipping blank lines; returns the text after "ITEM:".
  bool next_item(std::string& item, bool eof_ok) {
    while (read_line()) {
      const std::string t = trim(line_);
      if (t.empty()) continue;
      if (t.rfind("ITEM:", 0) != 0) fail(line_no_, "expected an \"ITEM:\" line, got \"" + t.substr(0, 60) + "\"");
      item = trim(t.substr(5));
      return true;
    }
    if (!eof_ok) fail(line_no_, "file ends in the middle of a timestep header (truncated step)");
    return false;
  }

  std::string value_line(const std::string& of_item) {
    if (!read_line()) fail(line_no_, "file ends after \"ITEM: " + of_item + "\" (truncated step)");
    return trim(line_);
  }

  template <class T>
  T parse_number(const std::string& text, long line, const std::string& what) const {
    T value{};
    const char* first = text.data();
    const char* last = text.data() + text.size();
    if (!text.empty() && *first == '+') ++first;
    const auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || ptr != last || first == last)
      fail(line, what + ": expected a number, got \"" + text + "\"");
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(value)) fail(line, what + ": expected a finite number, got \"" + text + "\"");
    }
    return value;
  }

  void expect_item(const std::string& item, const std::string& wanted) {
    if (item.rfind(wanted, 0) != 0)
      fail(line_no_, "expected \"ITEM: " + wanted + "\", got \"ITEM: " + item + "\" (ITEM missing or out of order)");
  }

  dem::Frame read_step(std::string item) {
    dem::Frame frame;
    std::optional<double> time;
    // Optional items LAMMPS may write before the timestep (dump_modify units/time yes).
    while (item.rfind("UNITS", 0) == 0 || (item.rfind("TIME", 0) == 0 && item.rfind("TIMESTEP", 0) != 0)) {
      const bool is_time = item.rfind("TIME", 0) == 0;
      const std::string v = value_line(item);
      if (is_time) time = parse_number<double>(v, line_no_, "ITEM: TIME");
      next_item(item, false);
    }
    expect_item(item, "TIMESTEP");
    step_line_ = line_no_;
    frame.step = parse_number<std::int64_t>(value_line("TIMESTEP"), line_no_, "timestep");
    frame.time = time ? *time : static_cast<double>(frame.step) * options_.timestep;

    next_item(item, false);
    expect_item(item, "NUMBER OF ATOMS");
    const long count_line = line_no_ + 1;
    const auto n = parse_number<long>(value_line("NUMBER OF ATOMS"), line_no_, "number of atoms");
    if (n < 1) fail(count_line, "number of atoms must be >= 1, got " + std::to_string(n));

    next_item(item, false);
    expect_item(item, "BOX BOUNDS");
    read_box(item, frame);

    next_item(item, false);
    expect_item(item, "ATOMS");
    read_atoms(item, static_cast<std::size_t>(n), count_line, frame);
    return frame;
  }

  double box_[3][2] = {};

  void read_box(const std::string& item, dem::Frame& frame) {
    const auto flags = split_words(item.substr(std::string("BOX BOUNDS").size()));
    const long item_line = line_no_;
    for (const auto& f : flags)
      if (f == "xy" || f == "xz" || f == "yz")
        fail(item_line, "triclinic box (tilt factors \"" + f + "\") is not supported: the shear cell is orthogonal");
    if (!flags.empty() && flags.size() != 3)
      fail(item_line, "expected three boundary flags (e.g. \"pp ff fm\"), got \"" + item + "\"");
    if (!flags.empty() && flags[0] != "pp")
      fail(item_line, "the x boundary must be periodic (\"pp\"), got \"" + flags[0] + "\"");
    for (int axis = 0; axis < 3; ++axis) {
      const std::string text = value_line("BOX BOUNDS");
      const auto words = split_words(text);
      if (words.size() == 3) fail(line_no_, "box line has a tilt factor (triclinic box is not supported)");
      if (words.size() != 2) fail(line_no_, "expected \"lo hi\" for the box, got \"" + text + "\"");
      box_[axis][0] = parse_number<double>(words[0], line_no_, "box lower bound");
      box_[axis][1] = parse_number<double>(words[1], line_no_, "box upper bound");
      if (!(box_[axis][1] > box_[axis][0]))
        fail(line_no_, "box upper bound " + words[1] + " is not above the lower bound " + words[0]);
    }
    frame.cell.length_x = box_[0][1] - box_[0][0];
    frame.cell.width = box_[1][1] - box_[1][0];
    frame.cell.z_bottom = box_[2][0];
    frame.cell.z_top = box_[2][1];
    frame.cell.wall_velocity = options_.wall_velocity;
    const auto check = [&](const std::optional<double>& expected, double got, const char* name) {
      if (expected && std::abs(got - *expected) > options_.box_tolerance * std::max(1.0, std::abs(*expected)))
        fail(item_line, std::string("box ") + name + " " + std::to_string(got) + " does not match the case (" +
                            std::to_string(*expected) + ")");
    };
    check(options_.expected_length_x, frame.cell.length_x, "length in x");
    check(options_.expected_width, frame.cell.width, "width in y");
  }

  struct Columns {
    int id = -1, type = -1, size = -1, mass = -1;
    bool size_is_diameter = false;
    int pos[3] = {-1, -1, -1};
    bool scaled[3] = {false, false, false};
    int vel[3] = {-1, -1, -1};
    int omega[3] = {-1, -1, -1};
    std::size_t count = 0;
  };

  Columns columns_of(const std::string& item) {
    const auto names = split_words(item.substr(std::string("ATOMS").size()));
    Columns c;
    c.count = names.size();
    static const char* axes = "xyz";
    for (std::size_t k = 0; k < names.size(); ++k) {
      const std::string& name = names[k];
      const int col = static_cast<int>(k);
      const auto set = [&](int& slot) {
        if (slot >= 0) fail(line_no_, "column \"" + name + "\" given twice (or with an alternative form)");
        slot = col;
      };
      if (name == "id")
        set(c.id);
      else if (name == "type")
        set(c.type);
      else if (name == "radius")
        set(c.size);
      else if (name == "diameter") {
        set(c.size);
        c.size_is_diameter = true;
      } else if (name == "mass")
        set(c.mass);
      for (int a = 0; a < 3; ++a) {
        const std::string ax(1, axes[a]);
        if (name == ax || name == ax + "u")
          set(c.pos[a]);
        else if (name == ax + "s" || name == ax + "su") {
          set(c.pos[a]);
          c.scaled[a] = true;
        } else if (name == "v" + ax)
          set(c.vel[a]);
        else if (name == "omega" + ax)
          set(c.omega[a]);
      }
    }
    const auto need = [&](int slot, const std::string& what) {
      if (slot < 0) fail(line_no_, "missing column " + what + " in \"ITEM: " + item + "\"");
    };
    need(c.id, "\"id\"");
    need(c.type, "\"type\"");
    need(c.size, "\"radius\" (or \"diameter\")");
    for (int a = 0; a < 3; ++a) {
      need(c.pos[a], std::string("\"") + axes[a] + "\" (or " + axes[a] + "u/" + axes[a] + "s)");
      need(c.vel[a], std::string("\"v") + axes[a] + "\"");
    }
    return c;
  }

  void read_atoms(const std::string& item, std::size_t n, long count_line, dem::Frame& frame) {
    const Columns c = columns_of(item);
    const bool omega = c.omega[0] >= 0 && c.omega[1] >= 0 && c.omega[2] >= 0;
    // An atom line holds c.count words and their separators: at least 2 c.count - 1 bytes. A count
    // the rest of the file cannot hold is wrong; checked before the arrays are sized by it, so that
    // a bad count (e.g. 1e12) is this message instead of an allocation failure.
    const std::streamoff here = in_.tellg();
    const auto bytes_left = static_cast<std::uintmax_t>(here < 0 ? 0 : file_size_ - static_cast<std::uintmax_t>(here));
    if (n > (bytes_left + 1) / (2 * c.count))
      fail(count_line, "number of atoms " + std::to_string(n) + " is more than the " + std::to_string(bytes_left) +
                           " bytes left in the file can hold (wrong atom count or truncated step)");
    frame.resize(n);
    if (omega) {
      frame.wx.resize(n);
      frame.wy.resize(n);
      frame.wz.resize(n);
    }
    std::map<std::int64_t, long> line_of_id;
    double* pos[3] = {frame.x.data(), frame.y.data(), frame.z.data()};
    double* vel[3] = {frame.vx.data(), frame.vy.data(), frame.vz.data()};
    double* om[3] = {frame.wx.data(), frame.wy.data(), frame.wz.data()};
    static const char* axes = "xyz";
    for (std::size_t i = 0; i < n; ++i) {
      if (!read_line())
        fail(line_no_,
             "file ends after " + std::to_string(i) + " of " + std::to_string(n) + " atom lines (truncated step)");
      const auto words = split_words(line_);
      if (!words.empty() && words[0] == "ITEM:")
        fail(line_no_, "found \"" + trim(line_) + "\" after " + std::to_string(i) + " atom lines, but line " +
                           std::to_string(count_line) + " says " + std::to_string(n) + " atoms (wrong atom count)");
      if (words.size() != c.count)
        fail(line_no_, "expected " + std::to_string(c.count) + " fields, got " + std::to_string(words.size()));
      const auto num = [&](int col, const std::string& what) {
        return parse_number<double>(words[col], line_no_, "column " + std::to_string(col + 1) + " (" + what + ")");
      };
      frame.id[i] = parse_number<std::int64_t>(words[c.id], line_no_, "column " + std::to_string(c.id + 1) + " (id)");
      const auto type = parse_number<long>(words[c.type], line_no_, "column " + std::to_string(c.type + 1) + " (type)");
      const auto role = options_.types.species.find(type);
      if (role == options_.types.species.end())
        fail(line_no_, "atom type " + std::to_string(type) +
                           " has no mapping to small/large/wall (give it with --types or /calibration/types)");
      frame.species[i] = role->second;
      const double size = num(c.size, c.size_is_diameter ? "diameter" : "radius");
      if (!(size > 0)) fail(line_no_, "particle size must be > 0, got " + words[c.size]);
      frame.radius[i] = c.size_is_diameter ? 0.5 * size : size;
      const double r = frame.radius[i];
      frame.mass[i] = c.mass >= 0 ? num(c.mass, "mass") : options_.density * 4.0 / 3.0 * 3.141592653589793 * r * r * r;
      for (int a = 0; a < 3; ++a) {
        double p = num(c.pos[a], std::string(1, axes[a]));
        if (c.scaled[a]) p = box_[a][0] + p * (box_[a][1] - box_[a][0]);
        // y and x are measured from the box's lower side so that the side wall sits at y = 0.
        if (a < 2) p -= box_[a][0];
        pos[a][i] = p;
        vel[a][i] = num(c.vel[a], std::string("v") + axes[a]);
        if (omega) om[a][i] = num(c.omega[a], std::string("omega") + axes[a]);
      }
      const double L = frame.cell.length_x;
      pos[0][i] -= L * std::floor(pos[0][i] / L);
      const auto [it, inserted] = line_of_id.emplace(frame.id[i], line_no_);
      if (!inserted)
        fail(line_no_, "duplicate atom id " + std::to_string(frame.id[i]) + " (first at line " +
                           std::to_string(it->second) + ")");
    }
    sort_by_id(frame);
    place_walls(frame);
  }

  // The cell's z range is the wall spheres' centres (dem::CellGeometry), not LAMMPS's box, which
  // has margins; without wall particles the box is the best there is.
  static void place_walls(dem::Frame& f) {
    const double mid = 0.5 * (f.cell.z_bottom + f.cell.z_top);
    double lo = 0, hi = 0;
    std::size_t n_lo = 0, n_hi = 0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (f.species[i] != dem::Species::wall) continue;
      if (f.z[i] < mid) {
        lo += f.z[i];
        ++n_lo;
      } else {
        hi += f.z[i];
        ++n_hi;
      }
    }
    if (n_lo > 0) f.cell.z_bottom = lo / static_cast<double>(n_lo);
    if (n_hi > 0) f.cell.z_top = hi / static_cast<double>(n_hi);
  }

  static void sort_by_id(dem::Frame& f) {
    std::vector<std::size_t> order(f.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return f.id[a] < f.id[b]; });
    const auto permute = [&](auto& v) {
      if (v.size() != order.size()) return;
      auto copy = v;
      for (std::size_t k = 0; k < order.size(); ++k) v[k] = copy[order[k]];
    };
    permute(f.id);
    permute(f.species);
    permute(f.radius);
    permute(f.mass);
    permute(f.x);
    permute(f.y);
    permute(f.z);
    permute(f.vx);
    permute(f.vy);
    permute(f.vz);
    permute(f.wx);
    permute(f.wy);
    permute(f.wz);
  }
};

}  // namespace

TypeMap TypeMap::parse(const std::string& text, const std::string& origin) {
  TypeMap map;
  dem::Species current{};
  bool have_role = false;
  std::istringstream in(text);
  for (std::string part; std::getline(in, part, ',');) {
    part = trim(part);
    if (part.empty()) throw InputError(origin + ": empty entry in type map \"" + text + "\"");
    std::string number = part;
    const auto eq = part.find('=');
    if (eq != std::string::npos) {
      current = role_of(trim(part.substr(0, eq)), origin);
      have_role = true;
      number = trim(part.substr(eq + 1));
    }
    if (!have_role)
      throw InputError(origin + ": type map \"" + text + "\" must start with a role, e.g. small=1,large=2,wall=3");
    long type = 0;
    const auto [ptr, ec] = std::from_chars(number.data(), number.data() + number.size(), type);
    if (ec != std::errc() || ptr != number.data() + number.size())
      throw InputError(origin + ": type map entry \"" + part + "\": expected an integer atom type");
    add_type(map, type, current, origin);
  }
  if (map.species.empty()) throw InputError(origin + ": empty type map");
  return map;
}

TypeMap TypeMap::from_json(const JsonReader& reader) {
  TypeMap map;
  for (const char* role : {"small", "large", "wall"}) {
    if (!reader.has(role)) continue;
    const Json& value = reader.raw(role);
    const Json list = value.is_array() ? value : Json::array({value});
    for (const auto& t : list) {
      if (!t.is_number_integer() || t.get<long>() < 1)
        reader.fail(role, "an integer atom type >= 1 or a list of them", value);
      add_type(map, t.get<long>(), role_of(role, reader.pointer_of(role)), reader.pointer_of(role));
    }
  }
  reader.finish();
  if (map.species.empty()) throw InputError(reader.pointer() + ": the type map names no type (small, large, wall)");
  return map;
}

std::vector<dem::Frame> read_lammps_dump(const std::string& path, const DumpReadOptions& options) {
  return DumpParser(path, options).read_all();
}

std::vector<dem::Frame> read_lammps_dumps(const std::vector<std::string>& paths, const DumpReadOptions& options) {
  if (paths.empty()) throw InputError("no LAMMPS dump file given");
  struct Tagged {
    dem::Frame frame;
    std::string origin;
  };
  std::vector<Tagged> all;
  for (const auto& path : paths)
    for (auto& f : read_lammps_dump(path, options)) all.push_back({std::move(f), path});
  std::stable_sort(all.begin(), all.end(),
                   [](const Tagged& a, const Tagged& b) { return a.frame.step < b.frame.step; });
  const double tol = options.box_tolerance;
  const auto& first = all.front();
  for (std::size_t k = 1; k < all.size(); ++k) {
    const auto& f = all[k];
    if (f.frame.step == all[k - 1].frame.step)
      throw InputError(f.origin + ": timestep " + std::to_string(f.frame.step) + " also appears in " +
                       all[k - 1].origin);
    const auto differs = [&](double a, double b) { return std::abs(a - b) > tol * std::max(1.0, std::abs(b)); };
    if (differs(f.frame.cell.length_x, first.frame.cell.length_x) ||
        differs(f.frame.cell.width, first.frame.cell.width))
      throw InputError(f.origin + ": timestep " + std::to_string(f.frame.step) + ": box " +
                       std::to_string(f.frame.cell.length_x) + " x " + std::to_string(f.frame.cell.width) +
                       " does not match the box of timestep " + std::to_string(first.frame.step) + " (" +
                       std::to_string(first.frame.cell.length_x) + " x " + std::to_string(first.frame.cell.width) +
                       ")");
    if (f.frame.id != first.frame.id)
      throw InputError(f.origin + ": timestep " + std::to_string(f.frame.step) + " holds " +
                       std::to_string(f.frame.size()) + " atoms with other ids than timestep " +
                       std::to_string(first.frame.step) + " (" + std::to_string(first.frame.size()) +
                       "); trajectories need the same atoms in every step");
  }
  std::vector<dem::Frame> frames;
  frames.reserve(all.size());
  for (auto& t : all) frames.push_back(std::move(t.frame));
  return frames;
}

std::vector<std::string> expand_dump_paths(const std::vector<std::string>& patterns) {
  std::vector<std::string> paths;
  for (const auto& pattern : patterns) {
    if (pattern.find_first_of("*?[") == std::string::npos) {
      paths.push_back(pattern);
      continue;
    }
    glob_t g{};
    const int rc = glob(pattern.c_str(), 0, nullptr, &g);
    std::vector<std::string> found;
    if (rc == 0)
      for (std::size_t k = 0; k < g.gl_pathc; ++k) found.emplace_back(g.gl_pathv[k]);
    globfree(&g);
    if (found.empty()) throw InputError(pattern + ": no file matches this pattern");
    std::sort(found.begin(), found.end());
    paths.insert(paths.end(), found.begin(), found.end());
  }
  return paths;
}

std::string describe_dump_paths(const std::vector<std::string>& paths) {
  if (paths.empty()) return "no dumps";
  if (paths.size() == 1) return paths.front();
  return paths.front() + " (and " + std::to_string(paths.size() - 1) + " more)";
}

}  // namespace granseg::calibration
