#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

#include "stplace/model/constants.hpp"
#include "stplace/model/structure/structure.hpp"

using namespace stplace;

namespace {

using Triangles = std::vector<std::array<Vec3, 3>>;

// A rectangle as two triangles: corner o, sides u and v.
void add_rectangle(Triangles& t, Vec3 o, Vec3 u, Vec3 v) {
  t.push_back({o, o + u, o + u + v});
  t.push_back({o, o + u + v, o + v});
}

Vec3 elevated_x(double theta_rad) {  // in the x-z plane, theta above it towards -z
  return {std::cos(theta_rad), 0, -std::sin(theta_rad)};
}

// A UV sphere of radius r about c with 2 n (n - 1) triangles.
Triangles sphere(Vec3 c, double r, int n) {
  Triangles t;
  auto at = [&](int i, int j) {
    if (i == 0 || i == n) return c + Vec3{0, 0, i == 0 ? r : -r};  // one vertex per pole
    const double th = kPi * i / n, ph = 2 * kPi * (j % n) / n;     // the seam closes exactly
    return c + r * Vec3{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (i > 0) t.push_back({at(i, j), at(i + 1, j), at(i, j + 1)});
      if (i + 1 < n) t.push_back({at(i, j + 1), at(i + 1, j), at(i + 1, j + 1)});
    }
  return t;
}

}  // namespace

// A plate beside the boresight: the tracker at the origin looks along +x; the plate
// x = 1, y in [0.5, 1.5], z in [-0.5, 0.5]. Its nearest point to the boresight's
// line is (1, 0.5, 0): atan(0.5) = 26.5651 deg, by hand.
TEST(Structure, APlateBesideTheBoresight) {
  Triangles t;
  add_rectangle(t, {1, 0.5, -0.5}, {0, 1, 0}, {0, 0, 1});
  const Structure s(t);
  const Structure::View view = s.seen_from({0, 0, 0});
  EXPECT_NEAR(view.angular_distance({1, 0, 0}) / kDeg, std::atan(0.5) / kDeg, 1e-12);
  // Looking straight at it: 0; looking away: the far corner behind, by hand.
  EXPECT_EQ(view.angular_distance(normalized({1, 1, 0})), 0.0);
  EXPECT_NEAR(view.angular_distance({-1, 0, 0}), kPi - std::atan2(std::hypot(1.5, 0.5), 1.0),
              1e-12);
}

// The tracker's own mounting face, seen from an aperture raised 5 cm above it on a
// bracket: the face is the square |x|, |y| <= 0.5 in z = 0 (the outside is -z, its
// normal by the winding); the
// aperture is at (0.3, 0, -0.05), 0.2 m from the edge x = 0.5. A boresight up to 45 deg
// above the face towards +x clears it by theta + atan(0.05 / 0.2) (the near edge's
// depression; higher boresights are nearest the far corners); the zenith (-z) by 90 deg
// + the far corners' depression atan(0.05 / hypot(0.8, 0.5)), all by hand.
TEST(Structure, TheMountingFaceFromABracket) {
  Triangles t;
  add_rectangle(t, {-0.5, -0.5, 0}, {0, 1, 0}, {1, 0, 0});  // wound about -z
  const Structure s(t);
  const Structure::View view = s.seen_from({0.3, 0, -0.05});
  EXPECT_EQ(view.ignored_triangles(), 0u);
  for (double theta_deg : {0.0, 10.0, 45.0})
    EXPECT_NEAR(view.angular_distance(elevated_x(theta_deg * kDeg)) / kDeg,
                theta_deg + std::atan(0.25) / kDeg, 1e-9)
        << theta_deg;
  EXPECT_NEAR(view.angular_distance({0, 0, -1}) / kDeg,
              90 + std::atan(0.05 / std::hypot(0.8, 0.5)) / kDeg, 1e-9);
  // 5 mm above the face, the triangle under the aperture is its own mount, ignored; the
  // other half of the face (y >= x, 0.21 m away) is not: the zenith clears it by 90 deg +
  // its far corners' depression atan(0.005 / hypot(0.8, 0.5)).
  const Structure::View mount = s.seen_from({0.3, 0, -0.005});
  EXPECT_EQ(mount.ignored_triangles(), 1u);
  EXPECT_NEAR(mount.angular_distance({0, 0, -1}) / kDeg,
              90 + std::atan(0.005 / std::hypot(0.8, 0.5)) / kDeg, 1e-9);
  // Every triangle within 1 cm: nothing is left, pi.
  Triangles small;
  add_rectangle(small, {0.29, -0.01, 0}, {0, 0.02, 0}, {0.02, 0, 0});
  const Structure bracket(small);
  EXPECT_EQ(bracket.seen_from({0.3, 0, -0.005}).angular_distance({0, 0, -1}), kPi);
  // A head cannot look into its own mounting face (e . n < 0, n = -z by the winding),
  // however small the face and whatever the clearance: 1 deg into it is obstructed, and
  // so is straight through it; along the face (e . n = 0) it is not.
  EXPECT_EQ(bracket.seen_from({0.3, 0, -0.005}).angular_distance({0, 0, 1}), 0.0);
  EXPECT_EQ(mount.angular_distance(elevated_x(-1 * kDeg)), 0.0);
  EXPECT_EQ(mount.angular_distance({0, 0, 1}), 0.0);
  EXPECT_GT(mount.angular_distance({0, 1, 0}), 0.0);
  // The bracket 5 cm up leaves nothing out as the mount: through the face is blocked by
  // the ray test alone, as before.
  EXPECT_EQ(view.angular_distance({0, 0, 1}), 0.0);
}

// A closed mesh is wound outward whatever its file says: a cube whose faces all turn
// inward gets outward normals, so a head 5 mm off the centre of its +x face (the whole
// face its mount) looks out, clear by 90 deg + the depression of the face's corners,
// atan(0.005 / sqrt 2), and not in.
TEST(Structure, AClosedMeshIsWoundOutward) {
  Triangles inward;  // the cube |x|, |y|, |z| <= 1, each face wound about the inward normal
  add_rectangle(inward, {1, -1, -1}, {0, 0, 2}, {0, 2, 0});   // x = +1, normal -x
  add_rectangle(inward, {-1, -1, -1}, {0, 2, 0}, {0, 0, 2});  // x = -1, normal +x
  add_rectangle(inward, {-1, 1, -1}, {2, 0, 0}, {0, 0, 2});   // y = +1, normal -y
  add_rectangle(inward, {-1, -1, -1}, {0, 0, 2}, {2, 0, 0});  // y = -1, normal +y
  add_rectangle(inward, {-1, -1, 1}, {0, 2, 0}, {2, 0, 0});   // z = +1, normal -z
  add_rectangle(inward, {-1, -1, -1}, {2, 0, 0}, {0, 2, 0});  // z = -1, normal +z
  const Structure cube(inward);
  ASSERT_TRUE(cube.is_closed());
  for (const auto& t : cube.triangles()) {
    const Vec3 n = cross(t[1] - t[0], t[2] - t[0]);
    EXPECT_GT(dot(n, (1.0 / 3.0) * (t[0] + t[1] + t[2])), 0.0);  // outward: away from 0
  }
  const Structure::View head = cube.seen_from({1.005, 0, 0});
  EXPECT_EQ(head.ignored_triangles(), 2u);
  EXPECT_NEAR(head.angular_distance({1, 0, 0}) / kDeg,
              90 + std::atan(0.005 / std::sqrt(2.0)) / kDeg, 1e-9);
  EXPECT_EQ(head.angular_distance(normalized({-0.1, 1, 0})), 0.0);
}

// A triangle seen edge-on (the aperture in its plane): its projection is an arc of the
// horizon from az -45 to +33.7 deg; a boresight 45 deg above the horizon at az 0 is
// 45 deg from it; one at az 90 on the horizon is 90 - 33.69 deg from its end.
TEST(Structure, ATriangleSeenEdgeOn) {
  const Vec3 a{1, -1, 0}, b{2, -1, 0}, c{1.5, 1, 0};
  EXPECT_NEAR(angular_distance_to_triangle(normalized({1, 0, -1}), a, b, c) / kDeg, 45, 1e-9);
  EXPECT_NEAR(angular_distance_to_triangle({0, 1, 0}, a, b, c) / kDeg,
              90 - std::atan2(1, 1.5) / kDeg, 1e-9);
  EXPECT_EQ(angular_distance_to_triangle({1, 0, 0}, a, b, c), 0.0);
}

// 100 k triangles: a sphere of radius 1 at distance 3 subtends asin(1/3) = 19.471 deg, so
// a direction psi from its centre is psi - 19.471 deg from it (within the tessellation's
// 0.002 deg); the tree's pruned search equals the brute-force minimum exactly.
TEST(Structure, AHundredThousandTrianglesAgainstTheSphereAndBruteForce) {
  const Triangles t = sphere({3, 0, 0}, 1.0, 225);
  ASSERT_GE(t.size(), 100000u);
  const Structure s(t);
  EXPECT_TRUE(s.is_closed());
  EXPECT_TRUE(s.is_inside({3, 0.2, -0.1}));
  EXPECT_FALSE(s.is_inside({0, 0, 0}));
  EXPECT_NEAR(s.distance_m({0, 0, 0}), 2.0, 1e-3);
  const Structure::View view = s.seen_from({0, 0, 0});
  const double half = std::asin(1.0 / 3.0);
  for (double psi_deg : {0.0, 10.0, 19.0, 25.0, 60.0, 120.0, 180.0}) {
    const Vec3 e{std::cos(psi_deg * kDeg), std::sin(psi_deg * kDeg), 0};
    EXPECT_NEAR(view.angular_distance(e) / kDeg, std::max(0.0, psi_deg - half / kDeg), 2e-3)
        << psi_deg;
  }
  std::mt19937_64 random(7);
  std::normal_distribution<double> g;
  for (int k = 0; k < 20; ++k) {
    const Vec3 e = normalized({g(random), g(random), g(random)});
    double brute = kPi;
    for (const auto& tri : s.triangles())
      brute = std::min(brute, angular_distance_to_triangle(e, tri[0], tri[1], tri[2]));
    EXPECT_EQ(view.angular_distance(e), brute) << k;
  }
}

// A bus-like scene, non-convex and in pieces (a closed box, a second box touching it,
// an open plate for an array, a triangle seen edge-on), from apertures on and off its
// faces: the outline search (ray, then the kept edges) equals the brute-force minimum
// over every triangle, direction by direction.
TEST(Structure, TheOutlineSearchEqualsBruteForceOnABusLikeScene) {
  Triangles t;
  auto box = [&](Vec3 lo, Vec3 size) {
    const Vec3 x{size.x, 0, 0}, y{0, size.y, 0}, z{0, 0, size.z};
    add_rectangle(t, lo, y, x);
    add_rectangle(t, lo + z, x, y);
    add_rectangle(t, lo, x, z);
    add_rectangle(t, lo + y, z, x);
    add_rectangle(t, lo, z, y);
    add_rectangle(t, lo + x, y, z);
  };
  box({-0.5, -0.5, -0.5}, {1, 1, 1});
  box({0.5, -0.2, -0.2}, {0.3, 0.4, 0.4});
  add_rectangle(t, {-0.4, 0.6, -0.1}, {0.8, 0, 0}, {0, 1.5, 0.05});
  t.push_back({Vec3{-0.5, -0.8, -0.6}, Vec3{0.5, -0.8, -0.6}, Vec3{0, -0.8, -1.2}});
  const Structure s(t);
  std::mt19937_64 random(11);
  std::normal_distribution<double> g;
  // The second aperture lies in the last triangle's plane, 0.1 m off its edge.
  for (const Vec3 p : {Vec3{0, 0, -0.55}, Vec3{0.2, -0.8, -0.5}, Vec3{0.9, 0.3, 0.3}}) {
    const Structure::View view = s.seen_from(p);
    for (int k = 0; k < 400; ++k) {
      const Vec3 e = normalized({g(random), g(random), g(random)});
      double brute = kPi;
      for (const auto& tri : s.triangles())
        brute =
            std::min(brute, angular_distance_to_triangle(e, tri[0] - p, tri[1] - p, tri[2] - p));
      EXPECT_NEAR(view.angular_distance(e), brute, 1e-12) << k;
    }
  }
}

// What Structure::read says of a file it refuses ("" when it reads it).
static std::string message(const std::string& path) {
  try {
    Structure::read(path);
  } catch (const StructureError& e) {
    return e.what();
  }
  return "";
}

TEST(Structure, FilesUnitsAndBadMeshes) {
  const std::string dir = ::testing::TempDir();
  const std::string cube = dir + "stplace_cube.off";
  {
    std::ofstream out(cube);
    out << "OFF\n8 6 0\n";
    for (int i = 0; i < 8; ++i)
      out << (i & 1 ? 1000 : -1000) << " " << (i & 2 ? 1000 : -1000) << " "
          << (i & 4 ? 1000 : -1000) << "\n";
    out << "4 0 2 3 1\n4 4 5 7 6\n4 0 1 5 4\n4 2 6 7 3\n4 0 4 6 2\n4 1 3 7 5\n";
  }
  const Structure s = Structure::read(cube, 0.001);  // a millimetre export
  EXPECT_EQ(s.triangle_count(), 12u);                // six quads, fanned
  EXPECT_TRUE(s.is_closed());
  EXPECT_TRUE(s.is_inside({0.5, 0.5, 0.5}));
  EXPECT_FALSE(s.is_inside({1.5, 0, 0}));
  EXPECT_NEAR(s.bounds_m()[1].x, 1.0, 1e-15);
  // Looking along +x from (0, 0, -2), 1 m above the top face z = -1: the face's far edge
  // x = 1 is the nearest, atan(1 / 1) = 45 deg below the line.
  EXPECT_NEAR(s.seen_from({0, 0, -2}).angular_distance({1, 0, 0}) / kDeg, 45, 1e-9);

  EXPECT_NE(message(dir + "no_such_mesh.off").find("no such file"), std::string::npos);
  EXPECT_NE(message(dir).find("is a directory"), std::string::npos);
  const std::string text = dir + "stplace_not_a_mesh.off";
  std::ofstream(text) << "hello, I am not a mesh\n";
  EXPECT_NE(message(text).find("not a readable off mesh"), std::string::npos) << message(text);
  const std::string wrong = dir + "stplace_mesh.txt";
  std::ofstream(wrong) << "OFF\n";
  EXPECT_NE(message(wrong).find("unknown mesh format"), std::string::npos);
  const std::string nan = dir + "stplace_nan.off";
  std::ofstream(nan) << "OFF\n3 1 0\n0 0 0\n1 0 0\nnan 1 0\n3 0 1 2\n";
  EXPECT_FALSE(message(nan).empty());
  EXPECT_THROW(Structure(Triangles{{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{2, 0, 0}}}),
               StructureError);  // no area
}

// A face index past the vertex table made CGAL's mesh builder read out of bounds (a
// crash in PLY; in OBJ, index 0, accepted, refused or a crash by the path taken): each is
// refused before CGAL builds anything, naming the file's line and the index.
TEST(Structure, FaceIndicesOutsideTheVerticesAreRefusedWithTheirLine) {
  const std::string dir = ::testing::TempDir();
  const std::string ply = dir + "stplace_bad_index.ply";
  {
    std::ofstream out(ply);
    out << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
           "property float z\nelement face 6\nproperty list uchar int vertex_indices\n"
           "end_header\n";
    for (int i = 0; i < 8; ++i) out << (i & 1) << " " << ((i >> 1) & 1) << " " << (i >> 2) << "\n";
    out << "4 0 2 3 1\n4 4 5 7 6\n4 0 1 5 4\n4 2 6 7 3\n4 0 4 6 2\n4 1 3 7 100000000\n";
  }
  EXPECT_NE(message(ply).find(ply + ":23: face 6 refers to vertex 100000000, but the file has 8 "
                                    "vertices"),
            std::string::npos)
      << message(ply);
  const std::string obj = dir + "stplace_zero_index.obj";
  std::ofstream(obj) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 0 2 4\nf 1 3 4\nf 2 3 4\n";
  EXPECT_NE(message(obj).find(obj + ":6: face vertex index 0; OBJ indices start at 1"),
            std::string::npos)
      << message(obj);
  const std::string far = dir + "stplace_far_index.obj";
  std::ofstream(far) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n";
  EXPECT_NE(message(far).find(far + ":5: face vertex index 9, but the file has 3 vertices"),
            std::string::npos)
      << message(far);
  // A binary STL of 12 triangles whose header says 3: read as 3 triangles ("open") before.
  const std::string stl = dir + "stplace_bad_count.stl";
  {
    std::ofstream out(stl, std::ios::binary);
    const std::string header(80, ' ');
    out.write(header.data(), 80);
    const unsigned char count[4] = {3, 0, 0, 0};
    out.write(reinterpret_cast<const char*>(count), 4);
    const std::string triangle(50, '\0');
    for (int k = 0; k < 12; ++k) out.write(triangle.data(), 50);
  }
  EXPECT_NE(message(stl).find("a binary STL whose header counts 3 triangles, but its 684 bytes "
                              "hold 12"),
            std::string::npos)
      << message(stl);
  // The same files with good indices read.
  std::ofstream(far) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  EXPECT_EQ(Structure::read(far).triangle_count(), 1u);
}

// Files that would hang the reader, have it reserve gigabytes, or that CGAL's mesh
// builder refuses although the clearance test needs only their triangles.
TEST(Structure, HostileFilesAreRefusedAndNonManifoldMeshesRead) {
  const std::string dir = ::testing::TempDir();
  // Three triangles on one edge (a fin on a plate's edge): no polygon mesh, but triangles.
  const std::string fin = dir + "stplace_non_manifold.off";
  std::ofstream(fin) << "OFF\n5 3 0\n0 0 0\n1 0 0\n0.5 1 0\n0.5 -1 0\n0.5 0 1\n"
                        "3 0 1 2\n3 1 0 3\n3 0 1 4\n";
  const Structure s = Structure::read(fin);
  EXPECT_EQ(s.triangle_count(), 3u);
  EXPECT_FALSE(s.is_closed());
  // A header claiming 2e9 vertices in a file of a hundred bytes, in OFF and in PLY.
  const std::string off = dir + "stplace_huge_count.off";
  std::ofstream(off) << "OFF\n2000000000 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_NE(message(off).find(off + ": its header claims 2000000000 vertices and 1 faces"),
            std::string::npos)
      << message(off);
  const std::string ply = dir + "stplace_huge_count.ply";
  std::ofstream(ply) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                        "property float y\nproperty float z\nelement face 2000000000\n"
                        "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n"
                        "0 1 0\n3 0 1 2\n";
  EXPECT_NE(message(ply).find("its header claims 3 vertices and 2000000000 faces"),
            std::string::npos)
      << message(ply);
  // A FIFO (no writer: opening it would wait for ever) and a character device.
  const std::string fifo = dir + "stplace_mesh_fifo.obj";
  std::remove(fifo.c_str());
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(message(fifo).find("is not a regular file"), std::string::npos) << message(fifo);
  std::remove(fifo.c_str());
  const std::string device = dir + "stplace_urandom.stl";
  std::remove(device.c_str());
  ASSERT_EQ(symlink("/dev/urandom", device.c_str()), 0);
  EXPECT_NE(message(device).find("is not a regular file"), std::string::npos) << message(device);
  std::remove(device.c_str());
}
