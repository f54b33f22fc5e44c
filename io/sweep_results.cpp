#include "malha/io/sweep_results.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "malha/io/mesh_io.hpp"

namespace malha::io {

std::string SweepMethod::name() const {
  std::string n = to_string(kind);
  if ((kind == IntegratorKind::implicit || kind == IntegratorKind::quasi_newton) && scheme == TimeScheme::bdf2) n += ":bdf2";
  return n;
}

SweepMethod parse_sweep_method(const std::string& token) {
  for (const auto& [kind, name] : EnumNames<IntegratorKind>::table) {
    if (token == name) return {kind, TimeScheme::backward_euler};
    if ((kind == IntegratorKind::implicit || kind == IntegratorKind::quasi_newton) && token == std::string(name) + ":bdf2")
      return {kind, TimeScheme::bdf2};
  }
  throw Error("--integrators: '" + token.substr(0, 40) +
              "' is not one of explicit, paper, implicit, implicit:bdf2, quasi_newton, quasi_newton:bdf2");
}

namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cells.back() += '"', ++i;
      else if (c == '"') quoted = false;
      else cells.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.emplace_back();
    } else {
      cells.back() += c;
    }
  }
  return cells;
}

}  // namespace

std::vector<SweepRow> read_sweep_results(const std::string& csv_file) {
  std::istringstream in(read_file(csv_file));
  std::string line;
  long number = 1;
  if (!std::getline(in, line)) throw InputError(csv_file, 1, "empty: not a sweep's results.csv");
  const std::vector<std::string> header = split_csv(line);
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw InputError(csv_file, 1, "no column '" + name + "': not a sweep's results.csv");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t c_index = column("index"), c_role = column("role"), c_method = column("method"), c_dt = column("dt"),
                    c_grid = column("grid"), c_eta = column("eta"), c_wall = column("wall_seconds"), c_err = column("error_rms"),
                    c_finite = column("finite"), c_bounded = column("bounded");
  std::vector<SweepRow> rows;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    const std::vector<std::string> cells = split_csv(line);
    if (cells.size() != header.size())
      throw InputError(csv_file, number, std::to_string(cells.size()) + " cells for " + std::to_string(header.size()) + " columns");
    auto num = [&](std::size_t c) {
      if (cells[c].empty()) return std::nan("");
      char* end = nullptr;
      const double v = std::strtod(cells[c].c_str(), &end);
      if (end == cells[c].c_str() || *end) throw InputError(csv_file, number, header[c] + ": not a number");
      return v;
    };
    auto integer = [&](std::size_t c) {
      const double v = num(c);
      if (!(std::isfinite(v) && v == std::floor(v) && std::fabs(v) <= 1e9))
        throw InputError(csv_file, number, header[c] + ": not an integer");
      return static_cast<int>(v);
    };
    SweepRow r;
    r.index = integer(c_index);
    r.role = cells[c_role];
    r.method = cells[c_method];
    r.dt = num(c_dt);
    r.grid = cells[c_grid].empty() ? 0 : integer(c_grid);
    r.eta = num(c_eta);
    r.wall_seconds = num(c_wall);
    r.error_rms = num(c_err);
    r.measured = cells[c_finite] == "true" && cells[c_bounded] == "true" && std::isfinite(r.error_rms) &&
                 std::isfinite(r.wall_seconds) && std::isfinite(r.dt) && r.dt > 0;
    rows.push_back(r);
  }
  return rows;
}

std::optional<SweepRow> cheapest_within(const std::vector<SweepRow>& rows, double tolerance) {
  std::optional<SweepRow> best;
  for (const SweepRow& r : rows)
    if (r.role == "run" && r.measured && r.error_rms <= tolerance && (!best || r.wall_seconds < best->wall_seconds)) best = r;
  return best;
}

}  // namespace malha::io
