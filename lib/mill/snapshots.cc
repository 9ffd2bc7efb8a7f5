#include "mill/snapshots.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "core/error.h"

namespace clinker::mill {
namespace {

void write_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out) throw FileError(fmt::format("{}: cannot write snapshot", tmp.string()));
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace

SnapshotWriter::SnapshotWriter(std::filesystem::path directory, std::string stem)
    : directory_(std::move(directory)), stem_(std::move(stem)) {
  std::error_code ec;
  std::filesystem::create_directories(directory_, ec);
  if (ec) {
    throw FileError(fmt::format("{}: cannot create the snapshot directory: {}", directory_.string(),
                                ec.message()));
  }
}

void SnapshotWriter::write(const dem::Simulation& sim) {
  const auto& p = sim.particles();
  const std::size_t n = p.size();
  std::string text;
  text.reserve(n * 96 + 512);
  text += fmt::format("# vtk DataFile Version 3.0\nclinker mill charge, t = {:.9g} s\nASCII\n",
                      sim.time());
  text += fmt::format("DATASET POLYDATA\nPOINTS {} double\n", n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& x = p.position[i];
    text += fmt::format("{:.9g} {:.9g} {:.9g}\n", x.x, x.y, x.z);
  }
  text += fmt::format("VERTICES {} {}\n", n, 2 * n);
  for (std::size_t i = 0; i < n; ++i) text += fmt::format("1 {}\n", i);
  text += fmt::format("POINT_DATA {}\nSCALARS radius_m double 1\nLOOKUP_TABLE default\n", n);
  for (std::size_t i = 0; i < n; ++i) text += fmt::format("{:.6g}\n", p.radius[i]);
  text += "SCALARS speed_m_per_s double 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < n; ++i) {
    const auto& v = p.velocity[i];
    text += fmt::format("{:.6g}\n", std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z));
  }
  // The velocity itself, not only its size: what a charge-shape measurement needs (the
  // tangential speed against the radius, docs/mill.md, "Empirical checks").
  text += "VECTORS velocity_m_per_s double\n";
  for (std::size_t i = 0; i < n; ++i) {
    const auto& v = p.velocity[i];
    text += fmt::format("{:.6g} {:.6g} {:.6g}\n", v.x, v.y, v.z);
  }
  text += "SCALARS group int 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < n; ++i) text += fmt::format("{}\n", p.group[i]);
  text += "SCALARS id long 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < n; ++i) text += fmt::format("{}\n", p.id[i]);
  write_atomically(directory_ / fmt::format("{}_{:05d}.vtk", stem_, times_.size()), text);
  times_.push_back(sim.time());
}

void SnapshotWriter::finish() {
  std::string text = "{\n  \"file-series-version\" : \"1.0\",\n  \"files\" : [\n";
  for (std::size_t f = 0; f < times_.size(); ++f) {
    text += fmt::format("    {{ \"name\" : \"{}_{:05d}.vtk\", \"time\" : {:.9g} }}{}\n", stem_, f,
                        times_[f], f + 1 < times_.size() ? "," : "");
  }
  text += "  ]\n}\n";
  write_atomically(directory_ / (stem_ + ".vtk.series"), text);
}

ChargeFrame read_snapshot_frame(const std::filesystem::path& path, double density) {
  std::ifstream in(path);
  if (!in) throw FileError(fmt::format("{}: cannot open the snapshot", path.string()));
  auto fail = [&](std::string_view what) {
    throw FileError(fmt::format("{}: {}", path.string(), what));
  };
  ChargeFrame f;
  std::size_t n = 0;
  bool have_points = false, have_radius = false, have_velocity = false;
  std::string line;
  auto read_vectors = [&](std::vector<dem::Vec3>& out, std::string_view name) {
    out.resize(n);
    for (auto& v : out) {
      if (!(in >> v.x >> v.y >> v.z)) fail(fmt::format("{}: fewer than {} vectors", name, n));
    }
  };
  while (std::getline(in, line)) {
    if (line.rfind("POINTS ", 0) == 0) {
      std::istringstream ss(line.substr(7));
      if (!(ss >> n)) fail("POINTS: no count");
      read_vectors(f.position, "POINTS");
      have_points = true;
    } else if (line.rfind("SCALARS radius_m", 0) == 0) {
      std::getline(in, line);  // the lookup table
      f.radius.resize(n);
      for (auto& r : f.radius) {
        if (!(in >> r)) fail(fmt::format("radius_m: fewer than {} values", n));
      }
      have_radius = true;
    } else if (line.rfind("VECTORS velocity_m_per_s", 0) == 0) {
      read_vectors(f.velocity, "velocity_m_per_s");
      have_velocity = true;
    } else if (line.rfind("SCALARS group", 0) == 0) {
      std::getline(in, line);  // the lookup table
      f.group.resize(n);
      for (auto& g : f.group) {
        if (!(in >> g)) fail(fmt::format("group: fewer than {} values", n));
      }
    }
  }
  if (!have_points) fail("no POINTS");
  if (!have_radius) fail("no radius_m scalars");
  if (!have_velocity) fail("no velocity_m_per_s vectors (a frame written before they were)");
  f.mass.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    f.mass[i] = 4.0 / 3.0 * std::numbers::pi * std::pow(f.radius[i], 3) * density;
  }
  return f;
}

ChargeFrame particles_of_group(const ChargeFrame& frame, int group) {
  if (frame.group.empty()) return frame;
  ChargeFrame out;
  for (std::size_t i = 0; i < frame.position.size(); ++i) {
    if (frame.group[i] != group) continue;
    out.position.push_back(frame.position[i]);
    out.velocity.push_back(frame.velocity[i]);
    out.radius.push_back(frame.radius[i]);
    out.mass.push_back(frame.mass[i]);
    out.group.push_back(group);
  }
  return out;
}

}  // namespace clinker::mill
