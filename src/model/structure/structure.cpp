#include "stplace/model/structure/structure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include "stplace/model/constants.hpp"

namespace stplace {
namespace {

// Exact predicates: a ray exactly through an edge shared by two triangles meets them.
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Primitive = CGAL::AABB_triangle_primitive<K, std::vector<Triangle>::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

Point point(Vec3 v) {
  return {v.x, v.y, v.z};
}

// The angle from e to the minor great-circle arc from u to v (unit vectors), rad.
double angle_to_arc(Vec3 e, Vec3 u, Vec3 v) {
  const Vec3 n = cross(u, v);
  const double nn = norm(n);
  const double to_ends = std::min(angle_between(e, u), angle_between(e, v));
  if (nn < 1e-15) return to_ends;  // u and v coincide: a point
  // e's foot on the great circle lies on the arc iff it is on the inner side of both
  // planes through the ends perpendicular to the circle.
  if (dot(cross(u, e), n) >= 0.0 && dot(cross(e, v), n) >= 0.0) {
    const double s = std::abs(dot(e, n)) / nn;  // sine of the angle out of the plane
    return std::min(std::asin(std::min(1.0, s)), to_ends);
  }
  return to_ends;
}

}  // namespace

double angular_distance_to_triangle(Vec3 e, Vec3 a, Vec3 b, Vec3 c) {
  const Vec3 ua = normalized(a), ub = normalized(b), uc = normalized(c);
  // The directions of the triangle are the cone l1 a + l2 b + l3 c, l >= 0 (the plane
  // through p and an edge meets the sphere in that edge's great circle). e is inside
  // when the three barycentric triple products share the sign of det(a, b, c).
  const double d = dot(ua, cross(ub, uc));
  if (std::abs(d) > 1e-14) {
    const double l1 = dot(e, cross(ub, uc)), l2 = dot(e, cross(uc, ua)), l3 = dot(e, cross(ua, ub));
    if ((d > 0 && l1 >= 0 && l2 >= 0 && l3 >= 0) || (d < 0 && l1 <= 0 && l2 <= 0 && l3 <= 0))
      return 0.0;
  }
  // Outside (or seen edge-on, when the cone is flat): the nearest edge arc.
  return std::min({angle_to_arc(e, ua, ub), angle_to_arc(e, ub, uc), angle_to_arc(e, uc, ua)});
}

struct Structure::Impl {
  std::vector<std::array<Vec3, 3>> triangles;
  /// Each triangle's vertices as indices into `vertices` (equal coordinates merged).
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> faces;
  /// Every edge (its two vertices) with the triangles that share it.
  struct Edge {
    std::uint32_t a, b;
    std::vector<std::uint32_t> faces;
  };
  std::vector<Edge> edges;
  std::vector<Triangle> cgal_triangles;
  Tree tree;
  Mesh mesh;  ///< for the inside test; empty when the triangles are no polygon mesh
  bool closed = false;

  void build() {
    // The topology: which triangles meet at which edge (an edge shared by two
    // triangles folding away from the aperture is a silhouette, docs/model.md 16).
    std::map<std::array<double, 3>, std::uint32_t> index;
    vertices.clear();
    faces.clear();
    for (const auto& t : triangles) {
      std::array<std::uint32_t, 3> f{};
      for (int k = 0; k < 3; ++k) {
        const auto [it, added] = index.try_emplace({t[k].x, t[k].y, t[k].z},
                                                   static_cast<std::uint32_t>(vertices.size()));
        if (added) vertices.push_back(t[k]);
        f[k] = it->second;
      }
      faces.push_back(f);
    }
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> edge_of;
    edges.clear();
    for (std::uint32_t f = 0; f < faces.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t u = faces[f][k], v = faces[f][(k + 1) % 3];
        const auto key = std::minmax(u, v);
        const auto [it, added] = edge_of.try_emplace(key, edges.size());
        if (added) edges.push_back({key.first, key.second, {}});
        edges[it->second].faces.push_back(f);
      }
    cgal_triangles.clear();
    for (const auto& t : triangles)
      cgal_triangles.emplace_back(point(t[0]), point(t[1]), point(t[2]));
    tree.clear();
    tree.insert(cgal_triangles.begin(), cgal_triangles.end());
    tree.build();
    tree.accelerate_distance_queries();
    closed = !mesh.is_empty() && CGAL::is_closed(mesh) && CGAL::is_triangle_mesh(mesh);
  }
};

// The structure as seen from one aperture (docs/model.md 16). Outside the union of
// the triangles' projections, the nearest point of it lies on its boundary, which is
// made of projected edges that are not interior: an edge is interior when exactly two
// triangles share it and they lie on opposite sides of it as seen from the aperture
// (the surface continues across it); every other edge (a silhouette, where the
// surface folds away, a mesh boundary, an edge of three triangles, one seen edge-on)
// is kept. Keeping too many is safe (their points belong to the union); none that
// matters is dropped. Inside the union the distance is 0: the ray from the aperture
// along e meets a triangle (CGAL's AABB tree, exact predicates).
struct Structure::View::Data {
  struct Arc {
    Vec3 u, v;            ///< unit directions of the edge's ends
    Vec3 m;               ///< the centre of a cap holding the arc, unit
    double cos_r, sin_r;  ///< the cap's radius (half the arc)
  };
  std::vector<Arc> arcs;
  std::vector<char> ignored;  ///< per triangle: within kOwnMountDistance_m
  /// The unit normals (by the winding) of the mount's triangles: a boresight behind one
  /// of them looks into the face the head sits on.
  std::vector<Vec3> mount_normals;
};

namespace {

bool finite(Vec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

double area2(const std::array<Vec3, 3>& t) {
  return norm(cross(t[1] - t[0], t[2] - t[0]));
}

}  // namespace

Structure::Structure() : impl_(std::make_unique<Impl>()) {}
Structure::~Structure() = default;
Structure::Structure(Structure&&) noexcept = default;
Structure& Structure::operator=(Structure&&) noexcept = default;

namespace {
// The triangles as a CGAL mesh for the inside test: the same vertex given twice (a
// soup) is merged, and the soup becomes a mesh when it is one; else the mesh stays
// empty (only a closed mesh has an inside). A closed mesh's triangles are then taken
// from it, wound outward (a positive enclosed volume), whatever the file's winding:
// the mounting-face rule (docs/model.md 16) reads the outward normal from the winding.
void mesh_from_triangles(std::vector<std::array<Vec3, 3>>& triangles, Mesh& mesh) {
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> faces;
  for (const auto& t : triangles) {
    std::vector<std::size_t> face;
    for (const Vec3& v : t) {
      face.push_back(points.size());
      points.push_back(point(v));
    }
    faces.push_back(std::move(face));
  }
  namespace PMP = CGAL::Polygon_mesh_processing;
  PMP::merge_duplicate_points_in_polygon_soup(points, faces);
  if (!PMP::orient_polygon_soup(points, faces) || !PMP::is_polygon_soup_a_polygon_mesh(faces))
    return;
  PMP::polygon_soup_to_polygon_mesh(points, faces, mesh);
  if (!CGAL::is_closed(mesh) || !CGAL::is_triangle_mesh(mesh)) return;
  std::vector<std::array<Vec3, 3>> wound;
  double volume6 = 0.0;  // six times the signed volume (the divergence theorem)
  for (Mesh::Face_index f : mesh.faces()) {
    std::array<Vec3, 3> t{};
    int k = 0;
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      const Point& q = mesh.point(v);
      t[static_cast<std::size_t>(k++)] = {q.x(), q.y(), q.z()};
    }
    volume6 += dot(t[0], cross(t[1], t[2]));
    wound.push_back(t);
  }
  if (volume6 < 0.0) {
    for (auto& t : wound) std::swap(t[1], t[2]);
    CGAL::Polygon_mesh_processing::reverse_face_orientations(mesh);
  }
  triangles = std::move(wound);
}
}  // namespace

Structure::Structure(const std::vector<std::array<Vec3, 3>>& triangles) : Structure() {
  for (const auto& t : triangles) {
    if (!finite(t[0]) || !finite(t[1]) || !finite(t[2]))
      throw StructureError("a triangle has a non-finite vertex");
    if (area2(t) > 0.0) impl_->triangles.push_back(t);
  }
  if (impl_->triangles.empty()) throw StructureError("no triangles of non-zero area");
  mesh_from_triangles(impl_->triangles, impl_->mesh);
  impl_->build();
}

namespace {

// The line of the file (1-based) that holds face `face` (0-based) of a text mesh, for the
// message; 0 when it cannot be told (a binary file). OBJ: the face-th "f" line; OFF and
// ASCII PLY: the face-th data line after the header and the vertices.
std::size_t face_line(const std::string& path, const std::string& ext, std::size_t face,
                      std::size_t vertices) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t n = 0, seen = 0;
  if (ext == ".obj") {
    while (std::getline(in, line)) {
      ++n;
      if (line.rfind("f ", 0) == 0 && seen++ == face) return n;
    }
    return 0;
  }
  bool data = false;  // past the header
  std::size_t skip = vertices;
  bool counts = ext != ".off";  // OFF: the counts line comes after "OFF"
  while (std::getline(in, line)) {
    ++n;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (!data) {
      if (ext == ".ply") {
        if (line.rfind("format binary", 0) == 0) return 0;
        if (line.rfind("end_header", 0) == 0) data = true;
      } else if (!counts) {  // "OFF", possibly with the counts on the same line
        counts = true;
        std::istringstream words(line.substr(first));
        std::string word, more;
        words >> word;
        if (words >> more) data = true;
      } else {
        data = true;  // the counts line
      }
      continue;
    }
    if (skip > 0) {
      --skip;
      continue;
    }
    if (seen++ == face) return n;
  }
  return 0;
}

// The vertex and face counts an OFF or PLY header claims, refused when the file is too
// small to hold them (three numbers a vertex, at least a byte each): a header that claims
// 2e9 vertices would have CGAL reserve tables for them before reading one.
void check_header_counts(const std::string& path, const std::string& ext) {
  if (ext != ".off" && ext != ".ply") return;
  std::ifstream in(path, std::ios::binary);
  std::string line, word;
  unsigned long long vertices = 0, faces = 0;
  bool counts_next = false;
  for (int n = 0; n < 64 && std::getline(in, line); ++n) {
    std::istringstream words(line);
    if (!(words >> word) || word[0] == '#') continue;
    if (ext == ".ply") {
      std::string kind;
      unsigned long long count = 0;
      if (word == "end_header") break;
      if (word == "element" && words >> kind >> count) {
        if (kind == "vertex") vertices = count;
        if (kind == "face") faces = count;
      }
      continue;
    }
    // OFF: "OFF", then "nv nf ne" (on the same line or the next one)
    if (!counts_next && word.size() >= 3 && word.compare(word.size() - 3, 3, "OFF") == 0) {
      counts_next = true;
      if (!(words >> vertices)) continue;
    } else if (counts_next) {
      vertices = std::strtoull(word.c_str(), nullptr, 10);
    } else {
      break;
    }
    words >> faces;
    break;
  }
  const auto size = static_cast<unsigned long long>(std::filesystem::file_size(path));
  if (vertices > size / 3 || faces > size)
    throw StructureError(path + ": its header claims " + std::to_string(vertices) +
                         " vertices and " + std::to_string(faces) + " faces, but the file has " +
                         std::to_string(size) + " bytes: the header is wrong or the file cut");
}

// A mesh file as a polygon soup: its points and faces (vertex indices), as CGAL reads it.
struct Soup {
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> faces;
};

// CGAL's mesh builders take a face's vertex indices unchecked (an index past the vertex
// table reads out of bounds): every index is checked against the vertices first, from the
// file read as a polygon soup, and a bad one named with its file, line and value.
Soup read_checked_soup(const std::string& path, const std::string& ext) {
  if (ext == ".stl") {  // a binary STL (not "solid ..."): 80 bytes, a count, 50 bytes a triangle
    std::ifstream in(path, std::ios::binary);
    char head[84] = {};
    in.read(head, sizeof head);
    const std::string start(head, 5);
    const auto size = static_cast<unsigned long long>(std::filesystem::file_size(path));
    if (in.gcount() == 84 && start != "solid") {
      const auto count =
          static_cast<unsigned long long>(static_cast<unsigned char>(head[80])) |
          static_cast<unsigned long long>(static_cast<unsigned char>(head[81])) << 8 |
          static_cast<unsigned long long>(static_cast<unsigned char>(head[82])) << 16 |
          static_cast<unsigned long long>(static_cast<unsigned char>(head[83])) << 24;
      if (size != 84 + 50 * count)
        throw StructureError(path + ": a binary STL whose header counts " + std::to_string(count) +
                             " triangles, but its " + std::to_string(size) + " bytes hold " +
                             std::to_string(size < 84 ? 0 : (size - 84) / 50) +
                             (size >= 84 && (size - 84) % 50 ? " and a part of one" : "") +
                             " (84 + 50 bytes a triangle): the file is cut or its count wrong");
    }
  }
  if (ext == ".obj") {  // OBJ counts from 1 (negative: back from the last vertex read)
    std::size_t total = 0;
    {
      std::ifstream in(path, std::ios::binary);
      std::string line;
      while (std::getline(in, line)) total += line.rfind("v ", 0) == 0;
    }
    std::ifstream in(path, std::ios::binary);
    std::string line;
    std::size_t so_far = 0;
    for (std::size_t n = 1; std::getline(in, line); ++n) {
      so_far += line.rfind("v ", 0) == 0;
      if (line.rfind("f ", 0) != 0) continue;
      std::istringstream words(line.substr(2));
      std::string word;
      while (words >> word) {
        const std::string field = word.substr(0, word.find('/'));
        char* end = nullptr;
        const long long i = std::strtoll(field.c_str(), &end, 10);
        if (end == field.c_str()) continue;  // not a number: the reader refuses the file
        const std::string at = path + ":" + std::to_string(n) + ": ";
        if (i == 0) throw StructureError(at + "face vertex index 0; OBJ indices start at 1");
        if ((i > 0 && static_cast<unsigned long long>(i) > total) ||
            (i < 0 && static_cast<unsigned long long>(-i) > so_far))
          throw StructureError(at + "face vertex index " + field + ", but the file has " +
                               std::to_string(i > 0 ? total : so_far) +
                               (i > 0 ? " vertices" : " vertices before this line"));
      }
    }
  }
  Soup soup;
  std::vector<Point>& points = soup.points;
  std::vector<std::vector<std::size_t>>& faces = soup.faces;
  if (!CGAL::IO::read_polygon_soup(path, points, faces, CGAL::parameters::verbose(false)) ||
      faces.empty())
    throw StructureError(path + ": not a readable " + ext.substr(1) +
                         " mesh (CGAL::IO::read_polygon_soup found no faces)");
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (const std::size_t i : faces[f])
      if (i >= points.size()) {
        const std::size_t line = face_line(path, ext, f, points.size());
        const std::string where = line ? ":" + std::to_string(line) : "";
        const std::string index =
            ext == ".obj" ? std::to_string(i + 1) : std::to_string(i);  // as the file writes it
        throw StructureError(path + where + ": face " + std::to_string(f + 1) +
                             " refers to vertex " + index + ", but the file has " +
                             std::to_string(points.size()) + " vertices");
      }
  return soup;
}

}  // namespace

Structure Structure::read(const std::string& path, double unit_m) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) throw StructureError(path + ": no such file");
  if (std::filesystem::is_directory(status))
    throw StructureError(path + ": is a directory, not a mesh file");
  if (!std::filesystem::is_regular_file(status))  // a FIFO would hang, a device never end
    throw StructureError(path + ": is not a regular file (a device, a pipe or a socket)");
  const std::string ext = std::filesystem::path(path).extension().string();
  std::string lower = ext;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower != ".off" && lower != ".obj" && lower != ".stl" && lower != ".ply")
    throw StructureError(path + ": unknown mesh format \"" + ext +
                         "\"; expected .off, .obj, .stl or .ply");
  check_header_counts(path, lower);
  // The soup, not a polygon mesh: the clearance test needs only triangles, so a
  // non-manifold edge (three faces on it), which CGAL's mesh builder refuses, is read.
  const Soup soup = read_checked_soup(path, lower);
  for (std::size_t i = 0; i < soup.points.size(); ++i) {
    const Point& q = soup.points[i];
    if (!std::isfinite(q.x()) || !std::isfinite(q.y()) || !std::isfinite(q.z()))
      throw StructureError(path + ": vertex " + std::to_string(i) + " has a non-finite coordinate");
  }
  Structure s;
  for (const std::vector<std::size_t>& face : soup.faces) {
    std::vector<Vec3> ring;
    for (const std::size_t i : face) {
      const Point& q = soup.points[i];
      ring.push_back({q.x() * unit_m, q.y() * unit_m, q.z() * unit_m});
    }
    for (std::size_t k = 1; k + 1 < ring.size(); ++k) {  // a fan from the first vertex
      const std::array<Vec3, 3> t{ring[0], ring[k], ring[k + 1]};
      if (area2(t) > 0.0) s.impl_->triangles.push_back(t);
    }
  }
  if (s.impl_->triangles.empty()) throw StructureError(path + ": the mesh has no triangles");
  mesh_from_triangles(s.impl_->triangles, s.impl_->mesh);
  s.impl_->build();
  return s;
}

std::size_t Structure::triangle_count() const {
  return impl_->triangles.size();
}
const std::vector<std::array<Vec3, 3>>& Structure::triangles() const {
  return impl_->triangles;
}
std::array<Vec3, 2> Structure::bounds_m() const {
  const CGAL::Bbox_3 b = impl_->tree.bbox();
  return {Vec3{b.xmin(), b.ymin(), b.zmin()}, Vec3{b.xmax(), b.ymax(), b.zmax()}};
}
bool Structure::is_closed() const {
  return impl_->closed;
}
bool Structure::ray_meets(Vec3 origin_m, Vec3 e, double skip_m) const {
  std::vector<Primitive::Id> hits;
  impl_->tree.all_intersected_primitives(K::Ray_3(point(origin_m), K::Vector_3(e.x, e.y, e.z)),
                                         std::back_inserter(hits));
  for (const Primitive::Id& id : hits) {
    const auto& t = impl_->triangles[static_cast<std::size_t>(id - impl_->cgal_triangles.begin())];
    if (std::sqrt(CGAL::to_double(CGAL::squared_distance(
            point(origin_m), Triangle(point(t[0]), point(t[1]), point(t[2]))))) >= skip_m)
      return true;
  }
  return false;
}

bool Structure::is_inside(Vec3 p) const {
  if (!impl_->closed) return false;
  const CGAL::Side_of_triangle_mesh<Mesh, K> side(impl_->mesh);
  return side(point(p)) == CGAL::ON_BOUNDED_SIDE;
}
double Structure::distance_m(Vec3 p) const {
  return std::sqrt(impl_->tree.squared_distance(point(p)));
}

Structure::View Structure::seen_from(Vec3 p) const {
  return View(*this, p);
}

Structure::View::View(const Structure& s, Vec3 p) : structure_(&s), p_(p) {
  const Impl& im = *s.impl_;
  auto data = std::make_shared<Data>();
  const double own2 = kOwnMountDistance_m * kOwnMountDistance_m;
  data->ignored.resize(im.triangles.size());
  for (std::size_t i = 0; i < im.triangles.size(); ++i) {
    data->ignored[i] = CGAL::squared_distance(point(p), im.cgal_triangles[i]) < own2;
    ignored_ += data->ignored[i] != 0;
    const auto& t = im.triangles[i];
    if (data->ignored[i])
      data->mount_normals.push_back(normalized(cross(t[1] - t[0], t[2] - t[0])));
  }
  // The side of edge (a, b) a triangle's third vertex c is on, seen from p: the sign of
  // det(a - p, b - p, c - p) (0: seen edge-on).
  auto side = [&](std::uint32_t a, std::uint32_t b, std::uint32_t f) {
    const auto& face = im.faces[f];
    std::uint32_t c = face[0];
    for (std::uint32_t v : face)
      if (v != a && v != b) c = v;
    const double d = dot(im.vertices[a] - p, cross(im.vertices[b] - p, im.vertices[c] - p));
    return (d > 0) - (d < 0);
  };
  for (const Impl::Edge& edge : im.edges) {
    std::vector<std::uint32_t> faces;
    for (std::uint32_t f : edge.faces)
      if (!data->ignored[f]) faces.push_back(f);
    if (faces.empty()) continue;
    if (faces.size() == 2) {
      const int s0 = side(edge.a, edge.b, faces[0]), s1 = side(edge.a, edge.b, faces[1]);
      if (s0 != 0 && s1 != 0 && s0 != s1) continue;  // interior: the surface goes on
    }
    Data::Arc arc;
    arc.u = normalized(im.vertices[edge.a] - p);
    arc.v = normalized(im.vertices[edge.b] - p);
    const Vec3 mid = arc.u + arc.v;
    if (norm(mid) < 1e-12) {  // ends opposite: an edge through the aperture, no cap
      arc.m = arc.u, arc.cos_r = -1.0, arc.sin_r = 0.0;
    } else {
      arc.m = normalized(mid);
      const double r = angle_between(arc.m, arc.u);
      arc.cos_r = std::cos(r), arc.sin_r = std::sin(r);
    }
    data->arcs.push_back(arc);
  }
  data_ = std::move(data);
}

double Structure::View::angular_distance(Vec3 e) const {
  const Impl& im = *structure_->impl_;
  const Data& d = *data_;
  for (const Vec3& n : d.mount_normals)
    if (dot(e, n) < 0.0) return 0.0;  // into its own mounting face, whatever the clearance
  // Inside the union: the ray along e meets a triangle that is not the aperture's mount.
  std::vector<Primitive::Id> hits;
  im.tree.all_intersected_primitives(K::Ray_3(point(p_), K::Vector_3(e.x, e.y, e.z)),
                                     std::back_inserter(hits));
  for (const Primitive::Id& id : hits)
    if (!d.ignored[static_cast<std::size_t>(id - im.cgal_triangles.begin())]) return 0.0;
  // Outside: the nearest kept arc. An arc whose cap is farther than the best so far is
  // skipped without trigonometry: angle(e, m) - r >= best iff e . m <= cos(best + r).
  double best = kPi, cos_best = -1.0, sin_best = 0.0;
  for (const Data::Arc& arc : d.arcs) {
    const double limit = cos_best * arc.cos_r - sin_best * arc.sin_r;          // cos(best + r)
    const bool beyond_pi = sin_best * arc.cos_r + cos_best * arc.sin_r < 0.0;  // best + r > pi
    if (!beyond_pi && dot(e, arc.m) <= limit) continue;
    const double a = angle_to_arc(e, arc.u, arc.v);
    if (a < best) best = a, cos_best = std::cos(a), sin_best = std::sin(a);
  }
  return best;
}

}  // namespace stplace
