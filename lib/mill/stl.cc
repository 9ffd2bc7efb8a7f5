#include "mill/stl.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "core/error.h"

namespace clinker::mill {
namespace {

using dem::Vec3;

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& rule) {
  throw FileError(fmt::format("liner STL {}: {}", path.string(), rule));
}

// Welds vertices with bitwise-equal coordinates (CAD exporters write shared corners identically).
class Welder {
 public:
  uint32_t add(Vec3 v) {
    const auto key = std::make_tuple(v.x, v.y, v.z);
    auto [it, inserted] = index_.try_emplace(key, static_cast<uint32_t>(mesh.vertices.size()));
    if (inserted) mesh.vertices.push_back(v);
    return it->second;
  }
  TriangleMesh mesh;

 private:
  std::map<std::tuple<double, double, double>, uint32_t> index_;
};

void add_facet(Welder& w, const std::filesystem::path& path, std::size_t facet,
               const std::array<Vec3, 3>& v, double scale) {
  for (const Vec3& p : v) {
    if (!dem::is_finite(p)) {
      fail(path, fmt::format("facet {}: a vertex coordinate is not a finite number", facet + 1));
    }
  }
  const Vec3 a = scale * v[0], b = scale * v[1], c = scale * v[2];
  const double area = 0.5 * dem::norm(dem::cross(b - a, c - a));
  const double size = std::max({dem::norm(b - a), dem::norm(c - b), dem::norm(a - c)});
  if (!(area > 1e-12 * size * size)) {
    fail(path, fmt::format("facet {} is degenerate (zero area): its three vertices are collinear "
                           "or coincide; every facet must be a proper triangle",
                           facet + 1));
  }
  w.mesh.triangles.push_back({w.add(a), w.add(b), w.add(c)});
}

float read_float_le(const unsigned char* p) {
  uint32_t u = uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
  return std::bit_cast<float>(u);
}

TriangleMesh read_binary(const std::filesystem::path& path, const std::string& bytes,
                         uint32_t count, double scale) {
  Welder w;
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  for (uint32_t t = 0; t < count; ++t) {
    const unsigned char* rec = data + 84 + 50 * std::size_t(t);
    std::array<Vec3, 3> v;
    for (int k = 0; k < 3; ++k) {
      const unsigned char* q = rec + 12 + 12 * k;
      v[k] = Vec3{read_float_le(q), read_float_le(q + 4), read_float_le(q + 8)};
    }
    add_facet(w, path, t, v, scale);
  }
  return std::move(w.mesh);
}

TriangleMesh read_ascii(const std::filesystem::path& path, const std::string& text, double scale) {
  std::istringstream in(text);
  std::string line;
  std::size_t line_no = 0;
  Welder w;
  enum class State { kSolid, kFacet, kLoop, kVertex, kEndLoop, kEndFacet, kDone };
  State state = State::kSolid;
  std::array<Vec3, 3> v;
  int nv = 0;
  std::size_t facet = 0;
  auto expect = [&](const std::string& what, const std::string& got) {
    fail(path, fmt::format("line {}: expected {}, found '{}' (ASCII STL grammar: solid / facet "
                           "normal / outer loop / 3 x vertex / endloop / endfacet / endsolid)",
                           line_no, what, got));
  };
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream words(line);
    std::string word;
    if (!(words >> word)) continue;  // blank line
    switch (state) {
      case State::kSolid:
        if (word != "solid") expect("'solid'", line);
        state = State::kFacet;
        break;
      case State::kFacet:
        if (word == "endsolid") {
          state = State::kDone;
        } else if (word == "facet") {
          std::string normal;
          if (!(words >> normal) || normal != "normal") expect("'facet normal nx ny nz'", line);
          state = State::kLoop;
        } else {
          expect("'facet' or 'endsolid'", line);
        }
        break;
      case State::kLoop: {
        std::string loop;
        if (word != "outer" || !(words >> loop) || loop != "loop") expect("'outer loop'", line);
        state = State::kVertex;
        nv = 0;
        break;
      }
      case State::kVertex: {
        double x, y, z;
        if (word != "vertex" || !(words >> x >> y >> z)) expect("'vertex x y z'", line);
        v[nv++] = Vec3{x, y, z};
        if (nv == 3) state = State::kEndLoop;
        break;
      }
      case State::kEndLoop:
        if (word != "endloop") expect("'endloop' after three vertices", line);
        state = State::kEndFacet;
        break;
      case State::kEndFacet:
        if (word != "endfacet") expect("'endfacet'", line);
        add_facet(w, path, facet++, v, scale);
        state = State::kFacet;
        break;
      case State::kDone:
        expect("nothing after 'endsolid'", line);
    }
  }
  if (state != State::kDone) {
    fail(path, fmt::format("ends at line {} before 'endsolid' (truncated ASCII STL?)", line_no));
  }
  return std::move(w.mesh);
}

void write_atomic(const std::filesystem::path& path, const std::string& bytes) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw FileError(fmt::format("liner STL {}: cannot open for writing", tmp.string()));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw FileError(fmt::format("liner STL {}: write failed", tmp.string()));
  }
  std::filesystem::rename(tmp, path);
}

void put_float_le(std::string& s, double value) {
  const uint32_t u = std::bit_cast<uint32_t>(static_cast<float>(value));
  for (int k = 0; k < 4; ++k) s.push_back(static_cast<char>((u >> (8 * k)) & 0xff));
}

}  // namespace

Vec3 TriangleMesh::normal(std::size_t t) const {
  const auto& tri = triangles[t];
  const Vec3 a = vertices[tri[0]], b = vertices[tri[1]], c = vertices[tri[2]];
  return dem::normalized(dem::cross(b - a, c - a));
}

double TriangleMesh::area(std::size_t t) const {
  const auto& tri = triangles[t];
  const Vec3 a = vertices[tri[0]], b = vertices[tri[1]], c = vertices[tri[2]];
  return 0.5 * dem::norm(dem::cross(b - a, c - a));
}

TriangleMesh read_stl(const std::filesystem::path& path, double scale) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the file (missing or unreadable)");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  TriangleMesh mesh;
  bool binary = false;
  uint32_t count = 0;
  if (bytes.size() >= 84) {
    const auto* d = reinterpret_cast<const unsigned char*>(bytes.data()) + 80;
    count = uint32_t(d[0]) | uint32_t(d[1]) << 8 | uint32_t(d[2]) << 16 | uint32_t(d[3]) << 24;
    binary = bytes.size() == 84 + 50 * std::size_t(count);
  }
  const bool solid = bytes.compare(0, 5, "solid") == 0;
  if (binary) {
    mesh = read_binary(path, bytes, count, scale);
  } else if (solid) {
    mesh = read_ascii(path, bytes, scale);
  } else if (bytes.size() >= 84) {
    fail(path, fmt::format("not an STL file: {} bytes, but a binary STL with the {} triangles its "
                           "header declares has 84 + 50 x {} = {} bytes, and an ASCII STL starts "
                           "with 'solid'",
                           bytes.size(), count, count, 84 + 50 * std::size_t(count)));
  } else {
    fail(path, fmt::format("not an STL file: {} bytes is shorter than a binary STL header (84 "
                           "bytes) and it does not start with 'solid'",
                           bytes.size()));
  }
  if (mesh.triangles.empty()) fail(path, "holds no facets");
  return mesh;
}

void write_stl_ascii(const std::filesystem::path& path, const TriangleMesh& mesh, double scale,
                     const std::string& name) {
  std::string s = fmt::format("solid {}\n", name);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Vec3 n = mesh.normal(t);
    s += fmt::format("  facet normal {:.9g} {:.9g} {:.9g}\n    outer loop\n", n.x, n.y, n.z);
    for (uint32_t k : mesh.triangles[t]) {
      const Vec3 v = (1.0 / scale) * mesh.vertices[k];
      s += fmt::format("      vertex {:.17g} {:.17g} {:.17g}\n", v.x, v.y, v.z);
    }
    s += "    endloop\n  endfacet\n";
  }
  s += fmt::format("endsolid {}\n", name);
  write_atomic(path, s);
}

void write_stl_binary(const std::filesystem::path& path, const TriangleMesh& mesh, double scale) {
  std::string s(80, '\0');
  const std::string header = "clinker binary STL";
  std::memcpy(s.data(), header.data(), header.size());
  const auto count = static_cast<uint32_t>(mesh.triangles.size());
  for (int k = 0; k < 4; ++k) s.push_back(static_cast<char>((count >> (8 * k)) & 0xff));
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Vec3 n = mesh.normal(t);
    put_float_le(s, n.x), put_float_le(s, n.y), put_float_le(s, n.z);
    for (uint32_t k : mesh.triangles[t]) {
      const Vec3 v = (1.0 / scale) * mesh.vertices[k];
      put_float_le(s, v.x), put_float_le(s, v.y), put_float_le(s, v.z);
    }
    s.push_back('\0'), s.push_back('\0');
  }
  write_atomic(path, s);
}

ClosestPoint closest_point_on_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
  // Barycentric tests against the Voronoi regions: vertices first, then edges, else the face.
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dem::dot(ab, ap), d2 = dem::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {a, Feature::kVertex0};
  const Vec3 bp = p - b;
  const double d3 = dem::dot(ab, bp), d4 = dem::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {b, Feature::kVertex1};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return {a + (d1 / (d1 - d3)) * ab, Feature::kEdge01};
  const Vec3 cp = p - c;
  const double d5 = dem::dot(ab, cp), d6 = dem::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {c, Feature::kVertex2};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return {a + (d2 / (d2 - d6)) * ac, Feature::kEdge20};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return {b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b), Feature::kEdge12};
  }
  const double denom = 1.0 / (va + vb + vc);
  return {a + (vb * denom) * ab + (vc * denom) * ac, Feature::kFace};
}

}  // namespace clinker::mill
