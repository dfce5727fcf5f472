#include "stplace/output/drawing.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <sstream>
#include <vector>

#include "output/format.hpp"
#include "stplace/core/error.hpp"
#include "stplace/model/constants.hpp"
#include "stplace/output/plot.hpp"

namespace stplace {
namespace {

struct P2 {
  double x = 0, y = 0;
};

// A view: the screen's right and up directions and the direction towards the viewer,
// all in body axes (right x up = towards).
struct View {
  std::string name;
  Vec3 right, up, toward;
  P2 project(Vec3 p) const { return {dot(p, right), dot(p, up)}; }
  double depth(Vec3 p) const { return dot(p, toward); }
};

View view_from(const std::string& name, Vec3 toward, Vec3 up_hint) {
  const Vec3 t = normalized(toward);
  const Vec3 up = normalized(up_hint - dot(up_hint, t) * t);
  return {name, cross(up, t), up, t};
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

using format::fmt;

// The convex hull of points (Andrew's monotone chain), counter-clockwise.
std::vector<P2> hull(std::vector<P2> p) {
  std::sort(p.begin(), p.end(), [](P2 a, P2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  if (p.size() < 3) return p;
  auto turn = [](P2 o, P2 a, P2 b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<P2> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && turn(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && turn(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// Points on the rim of a cone: apex p, axis e (unit), half-angle a, slant length L.
std::vector<Vec3> cone_rim(Vec3 p, Vec3 e, double a, double L, int n = 48) {
  const Vec3 helper = std::abs(e.z) < 0.9 ? Vec3{0, 0, 1} : Vec3{1, 0, 0};
  const Vec3 u = normalized(cross(e, helper)), w = cross(e, u);
  std::vector<Vec3> rim;
  for (int k = 0; k < n; ++k) {
    const double phi = 2 * kPi * k / n;
    rim.push_back(p +
                  L * (std::cos(a) * e + std::sin(a) * (std::cos(phi) * u + std::sin(phi) * w)));
  }
  return rim;
}

const char* kTrackerColours[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd",
                                 "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};

// What every panel of the drawing shows: the mesh, where the cones end and the Sun's
// directions are drawn, and the Sun's directions in body axes.
struct Scene {
  const Problem& problem;
  const Structure& structure;
  Vec3 centre;  ///< of the mesh's bounding box
  double cone_length, sun_radius;
  std::vector<Vec3> suns;
};

constexpr double kPanelWidth = 460, kPanelHeight = 380, kTop = 66;

// One panel's projection: everything drawn fitted into it, the same scale on both axes.
struct Panel {
  View view;
  double ox, oy, cx, cy, scale;
  P2 screen(Vec3 q) const {
    const P2 p = view.project(q);
    return {cx + scale * p.x, cy - scale * p.y};
  }
};

Panel fit_panel(const Scene& sc, const View& view, double ox, double oy) {
  std::vector<P2> all;
  for (const auto& t : sc.structure.triangles())
    for (const Vec3& q : t) all.push_back(view.project(q));
  // The Sun's directions about the body origin, where body axes start (not about the
  // mesh's bounding box: a wing off to one side would shift them).
  for (const Vec3& sun : sc.suns) all.push_back(view.project(sc.sun_radius * sun));
  for (const TrackerEntry& e : sc.problem.trackers)
    if (e.position_m)
      for (const Vec3& q : cone_rim(*e.position_m, e.tracker.boresight_B,
                                    std::max(e.clearance_rad, 0.5 * e.fov_rad), sc.cone_length))
        all.push_back(view.project(q));
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const P2& q : all)
    x0 = std::min(x0, q.x), x1 = std::max(x1, q.x), y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
  const double inner_w = kPanelWidth - 40, inner_h = kPanelHeight - 60;
  const double scale =
      std::min(inner_w / std::max(x1 - x0, 1e-9), inner_h / std::max(y1 - y0, 1e-9));
  return {view,
          ox,
          oy,
          ox + kPanelWidth / 2 - scale * 0.5 * (x0 + x1),
          oy + 30 + inner_h / 2 + scale * 0.5 * (y0 + y1),
          scale};
}

std::string points(const std::vector<P2>& ring) {
  std::string out;
  for (const P2& q : ring) out += num(q.x) + "," + num(q.y) + " ";
  return out;
}

// The Sun's directions in front of the body origin, or behind it (paler).
void draw_suns(std::ostream& o, const Scene& sc, const Panel& panel, bool behind) {
  const double centre_depth = panel.view.depth(Vec3{});
  for (const Vec3& sun : sc.suns) {
    const Vec3 q = sc.sun_radius * sun;  // about the body origin
    if ((panel.view.depth(q) < centre_depth) != behind) continue;
    const P2 p = panel.screen(q);
    o << "<circle cx=\"" << num(p.x) << "\" cy=\"" << num(p.y)
      << "\" r=\"3\" fill=\"#f2b705\" fill-opacity=\"" << (behind ? "0.35" : "0.8") << "\"/>\n";
  }
}

// Hidden faces removed by painting from the farthest triangle to the nearest, each
// shaded by how squarely it faces the viewer.
void draw_faces(std::ostream& o, const Scene& sc, const Panel& panel) {
  const Structure& s = sc.structure;
  const View& view = panel.view;
  std::vector<std::size_t> order(s.triangle_count());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::vector<double> depth(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    const auto& t = s.triangles()[i];
    depth[i] = (view.depth(t[0]) + view.depth(t[1]) + view.depth(t[2])) / 3;
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return depth[a] < depth[b]; });
  for (std::size_t i : order) {
    const auto& t = s.triangles()[i];
    const Vec3 n = normalized(cross(t[1] - t[0], t[2] - t[0]));
    const double light = 0.45 + 0.55 * std::abs(dot(n, normalized(view.toward + 0.3 * view.up)));
    const int g = static_cast<int>(std::lround(90 + 140 * light));
    char colour[16];
    std::snprintf(colour, sizeof colour, "#%02x%02x%02x", g * 9 / 10, g * 95 / 100, g);
    o << "<polygon class=\"face\" points=\""
      << points({panel.screen(t[0]), panel.screen(t[1]), panel.screen(t[2])}) << "\" fill=\""
      << colour << "\" stroke=\"" << colour << "\" stroke-width=\"0.6\"/>\n";
  }
}

// Each tracker's field of view (filled), the cone that must clear the structure (dashed)
// and its boresight, labelled; `v` numbers the panel (data-view).
void draw_trackers(std::ostream& o, const Scene& sc, const Panel& panel, std::size_t v) {
  for (std::size_t t = 0; t < sc.problem.trackers.size(); ++t) {
    const TrackerEntry& e = sc.problem.trackers[t];
    if (!e.position_m) continue;
    const char* colour = kTrackerColours[t % 8];
    const Vec3 p = *e.position_m, b = e.tracker.boresight_B;
    std::vector<P2> fov = {panel.screen(p)}, clear = {panel.screen(p)};
    for (const Vec3& q : cone_rim(p, b, 0.5 * e.fov_rad, sc.cone_length))
      fov.push_back(panel.screen(q));
    for (const Vec3& q : cone_rim(p, b, e.clearance_rad, sc.cone_length))
      clear.push_back(panel.screen(q));
    o << "<polygon class=\"clearance\" points=\"" << points(hull(clear))
      << "\" fill=\"none\" stroke=\"" << colour
      << "\" stroke-width=\"1.2\" stroke-dasharray=\"5 3\"/>\n"
      << "<polygon class=\"fov\" points=\"" << points(hull(fov)) << "\" fill=\"" << colour
      << "\" fill-opacity=\"0.3\" stroke=\"" << colour << "\" stroke-width=\"1\"/>\n";
    const P2 a = panel.screen(p), tip = panel.screen(p + 1.25 * sc.cone_length * b);
    o << "<line class=\"boresight\" data-view=\"" << v << "\" x1=\"" << num(a.x) << "\" y1=\""
      << num(a.y) << "\" x2=\"" << num(tip.x) << "\" y2=\"" << num(tip.y) << "\" stroke=\""
      << colour << "\" stroke-width=\"2\"/>\n"
      << "<circle cx=\"" << num(tip.x) << "\" cy=\"" << num(tip.y) << "\" r=\"3\" fill=\"" << colour
      << "\"/>\n<circle cx=\"" << num(a.x) << "\" cy=\"" << num(a.y)
      << "\" r=\"3\" fill=\"#ffffff\" stroke=\"" << colour << "\" stroke-width=\"1.5\"/>\n"
      << "<text x=\"" << num(tip.x + 5) << "\" y=\"" << num(tip.y - 4) << "\" fill=\"" << colour
      << "\" font-weight=\"bold\">" << plot::xml_escape(e.tracker.name) << "</text>\n";
  }
}

// The body axes, from the panel's corner.
void draw_body_axes(std::ostream& o, const Panel& panel) {
  const View& view = panel.view;
  const P2 base{panel.ox + 34, panel.oy + kPanelHeight - 30};
  const std::array<std::pair<Vec3, const char*>, 3> axes = {
      {{{1, 0, 0}, "X"}, {{0, 1, 0}, "Y"}, {{0, 0, 1}, "Z"}}};
  for (const auto& [axis, label] : axes) {
    const P2 d = view.project(axis);
    if (std::hypot(d.x, d.y) < 0.2) {  // along the line of sight
      o << "<text x=\"" << num(base.x + 3) << "\" y=\"" << num(base.y + 14)
        << "\" font-size=\"10\" fill=\"#333\">" << label
        << (view.depth(axis) > 0 ? " towards you" : " away") << "</text>\n";
      continue;
    }
    const P2 end{base.x + 22 * d.x, base.y - 22 * d.y};
    o << "<line x1=\"" << num(base.x) << "\" y1=\"" << num(base.y) << "\" x2=\"" << num(end.x)
      << "\" y2=\"" << num(end.y) << "\" stroke=\"#333\" stroke-width=\"1.2\"/>\n<text x=\""
      << num(end.x + 2 * d.x) << "\" y=\"" << num(end.y - 3 * d.y + 4)
      << "\" font-size=\"10\" fill=\"#333\">+" << label << "</text>\n";
  }
}

// One view: its frame and title, the Sun behind, the faces, the Sun in front, the
// trackers and the body axes.
// The envelope a part on a Sun-tracking drive sweeps (docs/model.md 20): its outline every
// 15 deg of drive angle, faint and dashed, behind the faces (which show it at angle 0).
void draw_envelopes(std::ostream& o, const Scene& sc, const Panel& panel) {
  const Problem& p = sc.problem;
  for (std::size_t k = 0; k < p.spacecraft->parts.size(); ++k) {
    const PartDrive& drive = p.flight.parts[k];
    if (drive.fixed_rad) continue;  // it does not move
    const SpacecraftPart& part = p.spacecraft->parts[k];
    o << "<g class=\"envelope\" fill=\"none\" stroke=\"#6f88b0\" stroke-opacity=\"0.55\" "
         "stroke-width=\"0.8\" stroke-dasharray=\"3 2\">";
    for (int a = 15; a < 360; a += 15) {
      std::vector<P2> outline;
      for (const auto& t : part.structure->triangles())
        for (const Vec3& q : t)
          outline.push_back(
              panel.screen(part.pivot_m + rotate_about(q - part.pivot_m, drive.axis_B, a * kDeg)));
      o << "<polygon points=\"" << points(hull(outline)) << "\"/>";
    }
    o << "</g>\n";
  }
}

void draw_panel(std::ostream& o, const Scene& sc, const View& view, std::size_t v) {
  const double ox = 10 + static_cast<double>(v % 2) * (kPanelWidth + 10),
               oy = kTop + static_cast<double>(v / 2) * (kPanelHeight + 10);
  const Panel panel = fit_panel(sc, view, ox, oy);
  o << "<rect x=\"" << num(ox) << "\" y=\"" << num(oy) << "\" width=\"" << num(kPanelWidth)
    << "\" height=\"" << num(kPanelHeight) << "\" fill=\"#f7f9fc\" stroke=\"#ccd\"/>\n"
    << "<text x=\"" << num(ox + 10) << "\" y=\"" << num(oy + 18) << "\" font-weight=\"bold\">"
    << plot::xml_escape(view.name) << "</text>\n";
  draw_suns(o, sc, panel, true);
  draw_envelopes(o, sc, panel);
  draw_faces(o, sc, panel);
  draw_suns(o, sc, panel, false);
  draw_trackers(o, sc, panel, v);
  draw_body_axes(o, panel);
}

// The heads' margins from the structure, under the panels.
void draw_margins(std::ostream& o, const Problem& problem) {
  const double y = kTop + 2 * kPanelHeight + 36;
  for (std::size_t t = 0; t < problem.trackers.size(); ++t) {
    const TrackerEntry& e = problem.trackers[t];
    const auto margin = e.structure_margin_rad(e.tracker.boresight_B);
    if (!margin) continue;
    o << "<text x=\"20\" y=\"" << num(y + 16 * static_cast<double>(t)) << "\" fill=\""
      << kTrackerColours[t % 8] << "\">"
      << plot::xml_escape(e.tracker.name + ": " +
                          (*margin >= 0 ? fmt("clears the structure by %.1f deg", *margin / kDeg)
                                        : fmt("OBSTRUCTED (%.1f deg)", *margin / kDeg)) +
                          fmt(", %.0f deg cone", e.clearance_rad / kDeg))
      << "</text>\n";
  }
  if (!problem.spacecraft->parts.empty()) {  // docs/model.md 20: their obstruction turns
    const double at = y + 16 * static_cast<double>(problem.trackers.size());
    o << "<text x=\"20\" y=\"" << num(at) << "\" fill=\"#555\">The margins are the fixed "
      << "mesh's. The moving parts are drawn at drive angle 0 (dashed: every 15 deg of their "
         "drive);</text>\n<text x=\"20\" y=\""
      << num(at + 16) << "\" fill=\"#555\">they obstruct a head part of the time: evaluate's "
      << "structure column.</text>\n";
  }
}

}  // namespace

// What the drawing shows: the fixed mesh and each moving part at drive angle 0
// (docs/model.md 20), one set of triangles.
Structure drawn_structure(const Problem& problem) {
  const Spacecraft& sc = *problem.spacecraft;
  std::vector<std::array<Vec3, 3>> triangles;
  if (sc.structure) triangles = sc.structure->triangles();
  for (const SpacecraftPart& part : sc.parts)
    for (const auto& t : part.structure->triangles()) triangles.push_back(t);
  return Structure(triangles);
}

std::string spacecraft_svg(const Problem& problem, const std::vector<Vec3>& suns) {
  if (!problem.spacecraft) throw InputError("spacecraft.mesh", "the problem has no mesh to draw");
  const Structure drawn = drawn_structure(problem);
  const Structure& s = drawn;
  const auto box = s.bounds_m();
  const double size = norm(box[1] - box[0]);
  const Scene scene{problem, s, 0.5 * (box[0] + box[1]), 0.3 * size, 0.62 * size, suns};
  const std::vector<View> views = {
      view_from("from +X_B (the flight direction)", {1, 0, 0}, {0, 0, -1}),
      view_from("from -Y_B", {0, -1, 0}, {0, 0, -1}),
      view_from("from the zenith (-Z_B), +X_B up", {0, 0, -1}, {1, 0, 0}),
      view_from("from +X_B, -Y_B and the zenith", {1, -1, -1}, {0, 0, -1}),
  };
  const double W = 2 * kPanelWidth + 30,
               H = kTop + 2 * kPanelHeight + 40 +
                   16 * static_cast<double>(problem.trackers.size() +
                                            (problem.spacecraft->parts.empty() ? 0 : 2));
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(W) << "\" height=\"" << num(H)
    << "\" viewBox=\"0 0 " << num(W) << " " << num(H)
    << "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  std::string name = problem.name;
  if (name.size() > 56) name = name.substr(0, 53) + "...";
  o << "<text x=\"20\" y=\"22\" font-size=\"16\" font-weight=\"bold\">"
    << plot::xml_escape("The spacecraft and its star trackers" + (name.empty() ? "" : ": " + name))
    << "</text>\n<text x=\"20\" y=\"40\" fill=\"#555\">"
    << plot::xml_escape(
           (problem.spacecraft->structure
                ? std::filesystem::path(problem.spacecraft->mesh_path).filename().string()
                : std::string("the moving parts")) +
           (problem.spacecraft->parts.empty() ? "" : " (parts at drive angle 0)") + ", " +
           std::to_string(s.triangle_count()) +
           " triangles, body axes (+Z_B nadir, -Z_B zenith). Filled cones: fields of view;")
    << "</text>\n<text x=\"20\" y=\"55\" fill=\"#555\">"
    << "dashed: clearance cones; arrows: boresights; yellow dots: the Sun over the first "
       "replication's sunlit steps (paler behind).</text>\n";
  for (std::size_t v = 0; v < views.size(); ++v) draw_panel(o, scene, views[v], v);
  draw_margins(o, problem);
  o << "</svg>\n";
  return o.str();
}

}  // namespace stplace
